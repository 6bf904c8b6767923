// PyTorch cross-checks: each test writes inputs and loadkit's outputs to a file and runs
// tests/nets/torch/cross_check.py, which recomputes them in torch and compares within the
// tolerances listed there (and in docs/nets.md). Skipped when /usr/bin/python3 cannot
// import torch (the script exits 77).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "nets/layers.h"
#include "nets/object_model.h"
#include "nets/params.h"
#include "tests/nets/grad_check.h"

namespace {

using nets_test::fill_uniform;

struct Array {
  std::string name;
  std::vector<std::uint32_t> dims;
  std::vector<float> data;
};

class CaseFile {
 public:
  void add(const std::string& name, std::vector<std::uint32_t> dims, const float* data) {
    std::size_t n = 1;
    for (auto d : dims) n *= d;
    arrays_.push_back({name, std::move(dims), std::vector<float>(data, data + n)});
  }
  void add(const std::string& name, std::vector<std::uint32_t> dims, const std::vector<float>& v) {
    add(name, std::move(dims), v.data());
  }
  // Writes the file and runs the script; returns its exit status.
  int run(const std::string& c) {
    // one file per test (not per case): two tests of one case may run in parallel under ctest
    const std::string path = std::string(LOADKIT_BINARY_DIR) + "/nets_torch_" +
                             ::testing::UnitTest::GetInstance()->current_test_info()->name() +
                             ".bin";
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) return -1;
    const std::uint32_t count = static_cast<std::uint32_t>(arrays_.size());
    std::fwrite("LKTC", 1, 4, f);
    std::fwrite(&count, 4, 1, f);
    for (const Array& a : arrays_) {
      const std::uint32_t nl = static_cast<std::uint32_t>(a.name.size()),
                          nd = static_cast<std::uint32_t>(a.dims.size());
      std::fwrite(&nl, 4, 1, f);
      std::fwrite(a.name.data(), 1, nl, f);
      std::fwrite(&nd, 4, 1, f);
      std::fwrite(a.dims.data(), 4, nd, f);
      std::fwrite(a.data.data(), 4, a.data.size(), f);
    }
    std::fclose(f);
    const std::string cmd = std::string("/usr/bin/python3 ") + LOADKIT_SOURCE_DIR +
                            "/tests/nets/torch/cross_check.py " + c + " " + path;
    const int rc = std::system(cmd.c_str());
    return rc == -1 ? -1 : WEXITSTATUS(rc);
  }

 private:
  std::vector<Array> arrays_;
};

#define RUN_CASE(file, name)                                                  \
  do {                                                                        \
    const int rc = (file).run(name);                                          \
    if (rc == 77) GTEST_SKIP() << "torch not importable by /usr/bin/python3"; \
    EXPECT_EQ(rc, 0) << "cross_check.py " << name << " reported a mismatch";  \
  } while (0)

TEST(TorchCrossCheck, Linear) {
  nets::Params p;
  nets::Linear l = nets::make_linear(p, 33, 17, "fc");
  nets::finalize(p);
  engine::Rng rng = engine::Rng::from_seed(1);
  nets::init(p, l, rng);
  const int rows = 9;
  std::vector<float> x(rows * 33), y(rows * 17), dy(rows * 17), dx(rows * 33);
  fill_uniform(x.data(), x.size(), rng);
  fill_uniform(dy.data(), dy.size(), rng);
  nets::forward(p, l, x.data(), rows, y.data());
  nets::zero_grad(p);
  nets::backward(p, l, x.data(), dy.data(), rows, dx.data(), false);
  CaseFile f;
  f.add("x", {rows, 33}, x);
  f.add("w", {17, 33}, nets::value(p, l.w));
  f.add("b", {17}, nets::value(p, l.b));
  f.add("dy", {rows, 17}, dy);
  f.add("out_y", {rows, 17}, y);
  f.add("out_dx", {rows, 33}, dx);
  f.add("out_dw", {17, 33}, nets::grad(p, l.w));
  f.add("out_db", {17}, nets::grad(p, l.b));
  RUN_CASE(f, "linear");
}

TEST(TorchCrossCheck, Conv2dStridedPadded) {
  nets::Params p;
  const int n = 3, cin = 3, cout = 8, k = 4, stride = 2, pad = 1, h = 12;
  nets::Conv2d c = nets::make_conv(p, cin, cout, k, stride, pad, h, h, "c");
  nets::finalize(p);
  engine::Rng rng = engine::Rng::from_seed(2);
  nets::init(p, c, rng);
  arena::Arena scratch(1 << 20, "s");
  std::vector<float> x(n * nets::in_size(c)), y(n * nets::out_size(c)), dy(y.size()), dx(x.size());
  fill_uniform(x.data(), x.size(), rng);
  fill_uniform(dy.data(), dy.size(), rng);
  nets::forward(p, c, x.data(), n, y.data(), scratch);
  nets::zero_grad(p);
  nets::backward(p, c, x.data(), dy.data(), n, dx.data(), scratch);
  const std::uint32_t ho = c.hout;
  const float meta[2] = {static_cast<float>(stride), static_cast<float>(pad)};
  CaseFile f;
  f.add("meta", {2}, meta);
  f.add("x", {n, h, h, cin}, x);
  f.add("w", {cout, k, k, cin}, nets::value(p, c.w));
  f.add("b", {cout}, nets::value(p, c.b));
  f.add("dy", {n, ho, ho, cout}, dy);
  f.add("out_y", {n, ho, ho, cout}, y);
  f.add("out_dx", {n, h, h, cin}, dx);
  f.add("out_dw", {cout, k, k, cin}, nets::grad(p, c.w));
  f.add("out_db", {cout}, nets::grad(p, c.b));
  RUN_CASE(f, "conv");
}

TEST(TorchCrossCheck, MaskedAttention) {
  const int B = 3, nq = 5, nk = 5, dk = 8, dv = 12;
  engine::Rng rng = engine::Rng::from_seed(3);
  std::vector<float> q(B * nq * dk), k(B * nk * dk), v(B * nk * dv), dout(B * nq * dv),
      probs(B * nq * nk), out(B * nq * dv), dq(q.size()), dkey(k.size()), dval(v.size());
  fill_uniform(q.data(), q.size(), rng, -2, 2);
  fill_uniform(k.data(), k.size(), rng, -2, 2);
  fill_uniform(v.data(), v.size(), rng);
  fill_uniform(dout.data(), dout.size(), rng);
  std::vector<float> mask = {1, 1, 0, 1, 0, 1, 1, 1, 1, 1, 0, 0, 1, 0, 0};
  arena::Arena scratch(1 << 16, "s");
  nets::attention_forward(q.data(), k.data(), v.data(), mask.data(), B, nq, nk, dk, dv,
                          probs.data(), out.data());
  nets::attention_backward(q.data(), k.data(), v.data(), probs.data(), dout.data(), B, nq, nk, dk,
                           dv, dq.data(), dkey.data(), dval.data(), scratch);
  CaseFile f;
  f.add("q", {B, nq, dk}, q);
  f.add("k", {B, nk, dk}, k);
  f.add("v", {B, nk, dv}, v);
  f.add("mask", {B, nk}, mask);
  f.add("dout", {B, nq, dv}, dout);
  f.add("out_out", {B, nq, dv}, out);
  f.add("out_dq", {B, nq, dk}, dq);
  f.add("out_dk", {B, nk, dk}, dkey);
  f.add("out_dv", {B, nk, dv}, dval);
  RUN_CASE(f, "attention");
}

void contrastive_case(nets::CapMode mode) {
  const int R = 6, K1 = 21, d = 16;  // K = 20 negatives, as in the paper
  const float tau = 0.05f, cap = 85.0f;
  engine::Rng rng = engine::Rng::from_seed(4);
  std::vector<float> pred(R * d), cands(R * K1 * d), dpred(R * d);
  fill_uniform(pred.data(), pred.size(), rng, -1.5f, 1.5f);
  fill_uniform(cands.data(), cands.size(), rng);
  // row 0: positive = 3 * pred, so its logit (> 85) is capped
  for (int t = 0; t < d; ++t) cands[t] = 3.0f * pred[t];
  const float loss = static_cast<float>(nets::contrastive_loss(
      pred.data(), cands.data(), R, K1, d, tau, cap, 1.0f, dpred.data(), nullptr, mode));
  const float meta[3] = {tau, cap, mode == nets::CapMode::kHard ? 1.0f : 0.0f};
  CaseFile f;
  f.add("meta", {3}, meta);
  f.add("pred", {R, d}, pred);
  f.add("cands", {R, K1, d}, cands);
  f.add("out_loss", {1}, &loss);
  f.add("out_dpred", {R, d}, dpred);
  RUN_CASE(f, "contrastive");
}

TEST(TorchCrossCheck, LoadContrastiveLossWithSoftCapAndTemperature) {
  contrastive_case(nets::CapMode::kSoft);
}

TEST(TorchCrossCheck, LoadContrastiveLossWithHardCapAndTemperature) {
  contrastive_case(nets::CapMode::kHard);
}

TEST(TorchCrossCheck, AdamSteps) {
  nets::Params p;
  const int n = 64, T = 7;
  nets::reserve(p, n, "w");
  nets::finalize(p);
  engine::Rng rng = engine::Rng::from_seed(5);
  std::vector<float> w0(n), grads(T * n);
  fill_uniform(w0.data(), n, rng);
  fill_uniform(grads.data(), grads.size(), rng, -0.1f, 0.1f);
  std::copy(w0.begin(), w0.end(), p.w);
  nets::AdamState s;
  nets::AdamConfig cfg;
  cfg.lr = 1e-3f;
  for (int t = 0; t < T; ++t) {
    std::copy(grads.begin() + t * n, grads.begin() + (t + 1) * n, p.g);
    nets::adam_step(p, s, cfg);
  }
  const float meta[4] = {cfg.lr, static_cast<float>(cfg.beta1), static_cast<float>(cfg.beta2),
                         cfg.eps};
  CaseFile f;
  f.add("meta", {4}, meta);
  f.add("w0", {n}, w0);
  f.add("grads", {T, n}, grads);
  f.add("out_w", {n}, p.w);
  f.add("out_m", {n}, p.m);
  f.add("out_v", {n}, p.v);
  RUN_CASE(f, "adam");
}

TEST(TorchCrossCheck, ClipGradNormOverTwoSets) {
  nets::Params a, b;
  nets::reserve(a, 10, "a");
  nets::reserve(b, 7, "b");
  nets::finalize(a);
  nets::finalize(b);
  engine::Rng rng = engine::Rng::from_seed(6);
  fill_uniform(a.g, 10, rng);
  fill_uniform(b.g, 7, rng);
  std::vector<float> g1(a.g, a.g + 10), g2(b.g, b.g + 7);
  nets::Params* sets[2] = {&a, &b};
  const float total = static_cast<float>(nets::clip_grad_norm(sets, 2, 0.076f));
  const float meta[1] = {0.076f};
  CaseFile f;
  f.add("meta", {1}, meta);
  f.add("g1", {10}, g1);
  f.add("g2", {7}, g2);
  f.add("out_g1c", {10}, a.g);
  f.add("out_g2c", {7}, b.g);
  f.add("out_total", {1}, &total);
  RUN_CASE(f, "clip");
}

}  // namespace
