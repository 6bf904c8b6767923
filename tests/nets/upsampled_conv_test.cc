#include "nets/upsampled_conv.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "arena/arena.h"
#include "tests/nets/grad_check.h"

namespace {

using nets_test::fill_uniform;

struct Layer {
  nets::Params p;
  nets::Conv2d c;
  arena::Arena scratch;
  Layer(int cin, int side, int cout = 1) {
    c = nets::make_conv(p, cin, cout, 3, 1, 1, side, side, "up.conv");
    scratch.init(sizeof(float) * nets::upsampled_scratch_floats(c, 8), "upsampled conv");
    nets::finalize(p);
    engine::Rng rng = engine::Rng::from_seed(3);
    nets::init(p, c, rng);
  }
};

// The reference: upsample2x, then the im2col convolution.
struct Reference {
  std::vector<float> up, y, dup, dlow, gw, gb;
};
Reference reference(Layer& L, const std::vector<float>& low, const std::vector<float>& dy, int n) {
  const nets::Conv2d& c = L.c;
  arena::Arena scratch;
  scratch.init(std::size_t{64} << 20, "reference");
  Reference r;
  r.up.resize(static_cast<std::size_t>(n) * nets::in_size(c));
  r.y.resize(static_cast<std::size_t>(n) * nets::out_size(c));
  r.dup.resize(r.up.size());
  r.dlow.resize(low.size());
  nets::upsample2x(low.data(), n, c.hin / 2, c.win / 2, c.cin, r.up.data());
  nets::forward(L.p, c, r.up.data(), n, r.y.data(), scratch);
  nets::zero_grad(L.p);
  nets::backward(L.p, c, r.up.data(), dy.data(), n, r.dup.data(), scratch);
  nets::upsample2x_backward(r.dup.data(), n, c.hin / 2, c.win / 2, c.cin, r.dlow.data());
  r.gw.assign(nets::grad(L.p, c.w), nets::grad(L.p, c.w) + 9 * c.cin * c.cout);
  r.gb.assign(nets::grad(L.p, c.b), nets::grad(L.p, c.b) + c.cout);
  return r;
}

void expect_close(const std::vector<float>& a, const std::vector<float>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  int bad = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::fabs(a[i] - b[i]) > 1e-5f + 1e-5f * std::fabs(b[i]) && ++bad <= 3)
      ADD_FAILURE() << what << "[" << i << "] " << a[i] << " vs " << b[i];
  EXPECT_EQ(bad, 0) << what;
}

// Channel counts below, at and past the 8-float lanes, one and several outputs, and sides
// with every border case.
TEST(UpsampledConv, IsUpsampleThenConvToRounding) {
  for (int cout : {1, 3, 16})
    for (int cin : {1, 5, 8, 13, 32}) {
      for (int side : {2, 8, 12}) {
        SCOPED_TRACE("cout " + std::to_string(cout) + " cin " + std::to_string(cin) + " side " +
                     std::to_string(side));
        Layer L(cin, side, cout);
        const int n = 3;
        engine::Rng rng = engine::Rng::from_seed(static_cast<std::uint64_t>(cin * 100 + side));
        std::vector<float> low(static_cast<std::size_t>(n) * nets::in_size(L.c) / 4);
        std::vector<float> dy(static_cast<std::size_t>(n) * nets::out_size(L.c));
        fill_uniform(low.data(), low.size(), rng);
        fill_uniform(dy.data(), dy.size(), rng);
        const Reference r = reference(L, low, dy, n);
        std::vector<float> y(r.y.size()), dlow(low.size(), 7.0f);  // dlow is written, not added
        nets::forward_upsampled(L.p, L.c, low.data(), n, y.data(), L.scratch);
        nets::zero_grad(L.p);
        nets::backward_upsampled(L.p, L.c, low.data(), dy.data(), n, dlow.data(), L.scratch);
        expect_close(y, r.y, "y");
        expect_close(dlow, r.dlow, "dlow");
        const int nw = 9 * cin * cout;
        expect_close(std::vector<float>(nets::grad(L.p, L.c.w), nets::grad(L.p, L.c.w) + nw), r.gw,
                     "dW");
        expect_close(std::vector<float>(nets::grad(L.p, L.c.b), nets::grad(L.p, L.c.b) + cout),
                     r.gb, "db");
      }
    }
}

// The activation is the layer's own: the same as a separate LeakyReLU pass.
TEST(UpsampledConv, FusedLeakyReluIsTheSeparatePass) {
  for (int cout : {1, 4}) {
    Layer L(6, 8, cout);
    const int n = 2;
    engine::Rng rng = engine::Rng::from_seed(5);
    std::vector<float> low(static_cast<std::size_t>(n) * nets::in_size(L.c) / 4);
    fill_uniform(low.data(), low.size(), rng);
    std::vector<float> plain(static_cast<std::size_t>(n) * nets::out_size(L.c)), fused(plain);
    nets::forward_upsampled(L.p, L.c, low.data(), n, plain.data(), L.scratch);
    nets::leaky_relu(plain.data(), static_cast<std::int64_t>(plain.size()));
    nets::forward_upsampled(L.p, L.c, low.data(), n, fused.data(), L.scratch, nets::Act::kLeaky);
    EXPECT_EQ(std::memcmp(plain.data(), fused.data(), sizeof(float) * plain.size()), 0);
  }
}

TEST(UpsampledConv, BackwardAddsIntoTheParameterGradients) {
  Layer L(4, 6);
  const int n = 2;
  engine::Rng rng = engine::Rng::from_seed(9);
  std::vector<float> low(static_cast<std::size_t>(n) * nets::in_size(L.c) / 4);
  std::vector<float> dy(static_cast<std::size_t>(n) * nets::out_size(L.c)), dlow(low.size());
  fill_uniform(low.data(), low.size(), rng);
  fill_uniform(dy.data(), dy.size(), rng);
  nets::zero_grad(L.p);
  nets::backward_upsampled(L.p, L.c, low.data(), dy.data(), n, dlow.data(), L.scratch);
  const std::vector<float> once(nets::grad(L.p, L.c.w), nets::grad(L.p, L.c.w) + 36);
  const float once_bias = nets::grad(L.p, L.c.b)[0];
  float* g = nets::grad(L.p, L.c.w);
  std::fill(g, g + 36, 1.0f);
  nets::grad(L.p, L.c.b)[0] = 1.0f;
  nets::backward_upsampled(L.p, L.c, low.data(), dy.data(), n, dlow.data(), L.scratch);
  for (int i = 0; i < 36; ++i) EXPECT_NEAR(g[i], once[i] + 1.0f, 1e-5f) << i;
  EXPECT_NEAR(nets::grad(L.p, L.c.b)[0], once_bias + 1.0f, 1e-5f);
}

// The same bits for no pool and for 2 and 3 threads (more tasks than images, and fewer).
TEST(UpsampledConv, AnyThreadCountGivesTheSameBits) {
  nets::set_min_task_macs(0);  // split every product that can be split
  for (int cout : {1, 32}) {
    Layer L(32, 16, cout);
    for (int n : {1, 2, 7}) {
      engine::Rng rng = engine::Rng::from_seed(static_cast<std::uint64_t>(n));
      std::vector<float> low(static_cast<std::size_t>(n) * nets::in_size(L.c) / 4);
      std::vector<float> dy(static_cast<std::size_t>(n) * nets::out_size(L.c));
      fill_uniform(low.data(), low.size(), rng);
      fill_uniform(dy.data(), dy.size(), rng);
      auto run = [&](nets::ThreadPool* pool) {
        std::vector<float> out(dy.size()), dlow(low.size());
        nets::zero_grad(L.p);
        nets::forward_upsampled(L.p, L.c, low.data(), n, out.data(), L.scratch, nets::Act::kLeaky,
                                pool);
        nets::backward_upsampled(L.p, L.c, low.data(), dy.data(), n, dlow.data(), L.scratch, pool);
        out.insert(out.end(), dlow.begin(), dlow.end());
        out.insert(out.end(), nets::grad(L.p, L.c.w), nets::grad(L.p, L.c.w) + 9 * 32 * cout);
        out.insert(out.end(), nets::grad(L.p, L.c.b), nets::grad(L.p, L.c.b) + cout);
        return out;
      };
      const std::vector<float> one = run(nullptr);
      for (int threads : {2, 3}) {
        nets::ThreadPool pool(threads);
        const std::vector<float> many = run(&pool);
        ASSERT_EQ(many.size(), one.size());
        EXPECT_EQ(std::memcmp(many.data(), one.data(), sizeof(float) * one.size()), 0)
            << cout << " outputs, " << n << " images, " << threads << " threads";
      }
    }
  }
  nets::set_min_task_macs(nets::kMinTaskMacs);
}

TEST(UpsampledConv, RefusesOtherShapes) {
  nets::Params p;
  const nets::Conv2d odd = nets::make_conv(p, 4, 1, 3, 1, 1, 7, 7, "b");
  const nets::Conv2d k5 = nets::make_conv(p, 4, 1, 5, 1, 2, 8, 8, "c");
  const nets::Conv2d strided = nets::make_conv(p, 4, 2, 3, 2, 1, 8, 8, "s");
  const nets::Conv2d wide = nets::make_conv(p, nets::kMaxUpsampledCin + 1, 1, 3, 1, 1, 8, 8, "d");
  for (const nets::Conv2d* c : {&odd, &k5, &strided, &wide})
    EXPECT_THROW(nets::check_upsampled(*c), std::invalid_argument);
  const nets::Conv2d ok = nets::make_conv(p, 4, 3, 3, 1, 1, 8, 8, "e");
  EXPECT_NO_THROW(nets::check_upsampled(ok));
}

}  // namespace
