// fuzz-libs: loadkit_nets loadkit_engine loadkit_arena
// Fuzzes the network layers with random valid shapes and inputs: conv -> LeakyReLU ->
// linear, and masked attention, forward and backward. Every output and gradient must be
// finite, attention rows must sum to 1 over present keys, and the scratch arena sized from
// the documented requirement (layers.h: im2col chunks of kConvColumnFloats, or one image's
// columns when larger) must never overflow.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "arena/arena.h"
#include "engine/rng.h"
#include "nets/layers.h"
#include "nets/params.h"

namespace {

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "nets_step: %s\n", what);
  std::abort();
}

void check_finite(const float* x, std::size_t n, const char* what) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) fail(what);
}

void fill(FuzzedDataProvider& in, std::vector<float>& v) {
  for (float& x : v)
    x = in.remaining_bytes() > 0 ? in.ConsumeFloatingPointInRange<float>(-4.0f, 4.0f) : 0.5f;
}

void conv_linear(FuzzedDataProvider& in) {
  const int cin = in.ConsumeIntegralInRange<int>(1, 4);
  const int cout = in.ConsumeIntegralInRange<int>(1, 8);
  const int k = in.ConsumeIntegralInRange<int>(1, 5);
  const int stride = in.ConsumeIntegralInRange<int>(1, 3);
  const int pad = in.ConsumeIntegralInRange<int>(0, 2);
  const int h = in.ConsumeIntegralInRange<int>(std::max(1, k - 2 * pad), 16);
  const int w = in.ConsumeIntegralInRange<int>(std::max(1, k - 2 * pad), 16);
  const int n = in.ConsumeIntegralInRange<int>(1, 3);
  const int out = in.ConsumeIntegralInRange<int>(1, 16);
  nets::Params p;
  const nets::Conv2d c = nets::make_conv(p, cin, cout, k, stride, pad, h, w, "fuzz.conv");
  const int flat = static_cast<int>(nets::out_size(c));
  const nets::Linear l = nets::make_linear(p, flat, out, "fuzz.fc");
  nets::finalize(p);
  engine::Rng rng = engine::Rng::from_seed(in.ConsumeIntegral<std::uint64_t>());
  nets::init(p, c, rng);
  nets::init(p, l, rng);
  std::vector<float> x(static_cast<std::size_t>(n * nets::in_size(c)));
  fill(in, x);
  std::vector<float> hid(static_cast<std::size_t>(n) * flat), y(static_cast<std::size_t>(n) * out);
  // the documented scratch need, plus alignment slack per allocation
  const std::size_t cols = static_cast<std::size_t>(k) * k * cin * c.hout * c.wout;
  const std::size_t need = std::max<std::size_t>(nets::kConvColumnFloats, cols) * 4 * 2 + 4096;
  arena::Arena scratch(need, "fuzz.scratch");
  try {
    nets::forward(p, c, x.data(), n, hid.data(), scratch);
    nets::leaky_relu(hid.data(), static_cast<std::int64_t>(hid.size()));
    nets::forward(p, l, hid.data(), n, y.data());
    check_finite(y.data(), y.size(), "non-finite output");
    std::vector<float> dy(y.size()), dh(hid.size()), dx(x.size());
    fill(in, dy);
    nets::zero_grad(p);
    nets::backward(p, l, hid.data(), dy.data(), n, dh.data(), false);
    nets::leaky_relu_backward(hid.data(), dh.data(), static_cast<std::int64_t>(dh.size()));
    nets::backward(p, c, x.data(), dh.data(), n, dx.data(), scratch);
    check_finite(dx.data(), dx.size(), "non-finite input gradient");
    check_finite(p.g, p.total, "non-finite parameter gradient");
  } catch (const arena::ArenaOverflow&) {
    fail("scratch arena overflow past the documented capacity");
  }
  if (scratch.used() != 0) fail("scratch not released");
}

void attention(FuzzedDataProvider& in) {
  const int B = in.ConsumeIntegralInRange<int>(1, 4);
  const int nq = in.ConsumeIntegralInRange<int>(1, 3);
  const int nk = in.ConsumeIntegralInRange<int>(1, 20);
  const int dk = in.ConsumeIntegralInRange<int>(1, 16);
  const int dv = in.ConsumeIntegralInRange<int>(1, 16);
  std::vector<float> q(B * nq * dk), k(B * nk * dk), v(B * nk * dv), mask(B * nk);
  fill(in, q);
  fill(in, k);
  fill(in, v);
  for (float& m : mask) m = in.ConsumeBool() ? 1.0f : 0.0f;
  std::vector<float> probs(B * nq * nk), out(B * nq * dv);
  nets::attention_forward(q.data(), k.data(), v.data(), mask.data(), B, nq, nk, dk, dv,
                          probs.data(), out.data());
  check_finite(out.data(), out.size(), "non-finite attention output");
  for (int b = 0; b < B; ++b) {
    bool any = false;
    for (int j = 0; j < nk; ++j) any |= mask[b * nk + j] != 0.0f;
    for (int i = 0; i < nq; ++i) {
      double s = 0;
      for (int j = 0; j < nk; ++j) {
        const float pj = probs[(b * nq + i) * nk + j];
        if (pj < 0.0f || (mask[b * nk + j] == 0.0f && pj != 0.0f)) fail("attention probability");
        s += pj;
      }
      if (any && std::fabs(s - 1.0) > 1e-4) fail("attention row does not sum to 1");
    }
  }
  std::vector<float> dout(out.size()), dq(q.size()), dkey(k.size()), dval(v.size());
  fill(in, dout);
  arena::Arena scratch(static_cast<std::size_t>(B) * nq * nk * 4 * 4 + 4096, "fuzz.attn");
  try {
    nets::attention_backward(q.data(), k.data(), v.data(), probs.data(), dout.data(), B, nq, nk, dk,
                             dv, dq.data(), dkey.data(), dval.data(), scratch);
  } catch (const arena::ArenaOverflow&) {
    fail("attention scratch overflow");
  }
  check_finite(dq.data(), dq.size(), "non-finite dq");
  check_finite(dkey.data(), dkey.size(), "non-finite dk");
  check_finite(dval.data(), dval.size(), "non-finite dv");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  if (in.ConsumeBool())
    conv_linear(in);
  else
    attention(in);
  return 0;
}
