#include "nets/layers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/nets/grad_check.h"

namespace {

using nets_test::check_grad;
using nets_test::dot;
using nets_test::fill_uniform;

TEST(Linear, ForwardMatchesDefinitionAndGradientsMatchFiniteDifferences) {
  nets::Params p;
  nets::Linear l = nets::make_linear(p, 7, 5, "fc");
  nets::finalize(p);
  engine::Rng rng = engine::Rng::from_seed(1);
  nets::init(p, l, rng);
  const int rows = 4;
  std::vector<float> x(rows * 7), y(rows * 5), r(rows * 5), dx(rows * 7);
  fill_uniform(x.data(), x.size(), rng);
  fill_uniform(r.data(), r.size(), rng);
  nets::forward(p, l, x.data(), rows, y.data());
  // definition: y = x W^T + b
  const float* w = nets::value(p, l.w);
  const float* b = nets::value(p, l.b);
  for (int i = 0; i < rows; ++i)
    for (int o = 0; o < 5; ++o) {
      double s = b[o];
      for (int k = 0; k < 7; ++k) s += static_cast<double>(x[i * 7 + k]) * w[o * 7 + k];
      EXPECT_NEAR(y[i * 5 + o], s, 1e-5);
    }
  nets::zero_grad(p);
  nets::backward(p, l, x.data(), r.data(), rows, dx.data(), false);
  auto loss = [&] {
    nets::forward(p, l, x.data(), rows, y.data());
    return dot(y.data(), r.data(), y.size());
  };
  check_grad(x.data(), dx.data(), x.size(), loss, "dx");
  check_grad(nets::value(p, l.w), nets::grad(p, l.w), 35, loss, "dW");
  check_grad(nets::value(p, l.b), nets::grad(p, l.b), 5, loss, "db");
  // accumulate adds onto what is there
  std::vector<float> dx2(dx.size(), 1.0f);
  nets::backward(p, l, x.data(), r.data(), rows, dx2.data(), true);
  for (std::size_t i = 0; i < dx.size(); ++i) EXPECT_FLOAT_EQ(dx2[i], dx[i] + 1.0f);
}

// Direct (naive) convolution in NHWC with [out, ky, kx, in] weights: the reference.
std::vector<double> naive_conv(const nets::Conv2d& c, const float* w, const float* b,
                               const float* x, int n) {
  std::vector<double> y(static_cast<std::size_t>(n) * nets::out_size(c));
  for (int i = 0; i < n; ++i)
    for (int oy = 0; oy < c.hout; ++oy)
      for (int ox = 0; ox < c.wout; ++ox)
        for (int o = 0; o < c.cout; ++o) {
          double s = b[o];
          for (int ky = 0; ky < c.k; ++ky)
            for (int kx = 0; kx < c.k; ++kx) {
              const int iy = oy * c.stride - c.pad + ky, ix = ox * c.stride - c.pad + kx;
              if (iy < 0 || iy >= c.hin || ix < 0 || ix >= c.win) continue;
              for (int ch = 0; ch < c.cin; ++ch)
                s += static_cast<double>(w[((o * c.k + ky) * c.k + kx) * c.cin + ch]) *
                     x[((i * c.hin + iy) * c.win + ix) * c.cin + ch];
            }
          y[((i * c.hout + oy) * c.wout + ox) * c.cout + o] = s;
        }
  return y;
}

struct ConvCase {
  int cin, cout, k, stride, pad, h;
};

class ConvTest : public ::testing::TestWithParam<ConvCase> {};

TEST_P(ConvTest, MatchesDirectConvolutionAndFiniteDifferences) {
  const ConvCase cc = GetParam();
  nets::Params p;
  nets::Conv2d c = nets::make_conv(p, cc.cin, cc.cout, cc.k, cc.stride, cc.pad, cc.h, cc.h, "c");
  nets::finalize(p);
  engine::Rng rng = engine::Rng::from_seed(2);
  nets::init(p, c, rng);
  arena::Arena scratch(1 << 22, "scratch");
  const int n = 3;
  std::vector<float> x(n * nets::in_size(c)), y(n * nets::out_size(c)), r(y.size()), dx(x.size());
  fill_uniform(x.data(), x.size(), rng);
  fill_uniform(r.data(), r.size(), rng);
  nets::forward(p, c, x.data(), n, y.data(), scratch);
  std::vector<double> ref = naive_conv(c, nets::value(p, c.w), nets::value(p, c.b), x.data(), n);
  for (std::size_t i = 0; i < y.size(); ++i) ASSERT_NEAR(y[i], ref[i], 1e-5) << i;
  nets::zero_grad(p);
  nets::backward(p, c, x.data(), r.data(), n, dx.data(), scratch);
  EXPECT_EQ(scratch.used(), 0u);
  auto loss = [&] {
    nets::forward(p, c, x.data(), n, y.data(), scratch);
    return dot(y.data(), r.data(), y.size());
  };
  check_grad(x.data(), dx.data(), x.size(), loss, "dx");
  check_grad(nets::value(p, c.w), nets::grad(p, c.w), c.w.size, loss, "dW");
  check_grad(nets::value(p, c.b), nets::grad(p, c.b), c.b.size, loss, "db");
}

INSTANTIATE_TEST_SUITE_P(Shapes, ConvTest,
                         ::testing::Values(ConvCase{1, 4, 8, 4, 0, 20}, ConvCase{3, 5, 4, 2, 1, 8},
                                           ConvCase{2, 3, 3, 1, 0, 6}, ConvCase{2, 4, 4, 4, 0, 9}));

TEST(Conv2d, ChunkedColumnsGiveTheSameResultAsOneImageAtATime) {
  // Many images force several im2col chunks; each image's output must not depend on it.
  nets::Params p;
  nets::Conv2d c = nets::make_conv(p, 8, 16, 4, 2, 1, 32, 32, "c");
  nets::finalize(p);
  engine::Rng rng = engine::Rng::from_seed(3);
  nets::init(p, c, rng);
  arena::Arena scratch(16 << 20, "scratch");
  const int n = 40;  // 40 * 256 * 128 floats of columns > kConvColumnFloats
  ASSERT_GT(static_cast<std::size_t>(n) * c.hout * c.wout * c.k * c.k * c.cin,
            nets::kConvColumnFloats);
  std::vector<float> x(n * nets::in_size(c)), y(n * nets::out_size(c)), y1(nets::out_size(c));
  fill_uniform(x.data(), x.size(), rng);
  nets::forward(p, c, x.data(), n, y.data(), scratch);
  for (int i : {0, 17, 39}) {
    nets::forward(p, c, x.data() + i * nets::in_size(c), 1, y1.data(), scratch);
    for (int j = 0; j < nets::out_size(c); ++j) ASSERT_EQ(y1[j], y[i * nets::out_size(c) + j]);
  }
}

TEST(LeakyRelu, SlopeAndBackward) {
  float x[4] = {-2.0f, -0.5f, 0.5f, 3.0f};
  nets::leaky_relu(x, 4);
  EXPECT_FLOAT_EQ(x[0], -2.0f * nets::kLeakySlope);
  EXPECT_FLOAT_EQ(x[3], 3.0f);
  float d[4] = {1, 1, 1, 1};
  nets::leaky_relu_backward(x, d, 4);
  EXPECT_FLOAT_EQ(d[1], nets::kLeakySlope);
  EXPECT_FLOAT_EQ(d[2], 1.0f);
}

TEST(Attention, MaskedKeysGetZeroWeightAndGradientsMatchFiniteDifferences) {
  const int B = 2, nq = 3, nk = 4, dk = 5, dv = 6;
  engine::Rng rng = engine::Rng::from_seed(4);
  std::vector<float> q(B * nq * dk), k(B * nk * dk), v(B * nk * dv), r(B * nq * dv);
  fill_uniform(q.data(), q.size(), rng, -2, 2);
  fill_uniform(k.data(), k.size(), rng, -2, 2);
  fill_uniform(v.data(), v.size(), rng);
  fill_uniform(r.data(), r.size(), rng);
  const float mask[B * nk] = {1, 0, 1, 1, 0, 1, 1, 0};
  std::vector<float> p(B * nq * nk), out(B * nq * dv);
  nets::attention_forward(q.data(), k.data(), v.data(), mask, B, nq, nk, dk, dv, p.data(),
                          out.data());
  for (int b = 0; b < B; ++b)
    for (int i = 0; i < nq; ++i) {
      double sum = 0;
      for (int j = 0; j < nk; ++j) {
        const float pij = p[(b * nq + i) * nk + j];
        if (mask[b * nk + j] == 0) {
          EXPECT_EQ(pij, 0.0f);
        }
        sum += pij;
      }
      EXPECT_NEAR(sum, 1.0, 1e-6);
    }
  // changing an absent key's value changes nothing
  std::vector<float> v2 = v;
  for (int t = 0; t < dv; ++t) v2[1 * dv + t] += 10.0f;
  std::vector<float> out2(out.size());
  nets::attention_forward(q.data(), k.data(), v2.data(), mask, B, nq, nk, dk, dv, p.data(),
                          out2.data());
  EXPECT_EQ(out, out2);

  arena::Arena scratch(1 << 16, "scratch");
  std::vector<float> dq(q.size()), dkey(k.size()), dval(v.size());
  nets::attention_forward(q.data(), k.data(), v.data(), mask, B, nq, nk, dk, dv, p.data(),
                          out.data());
  nets::attention_backward(q.data(), k.data(), v.data(), p.data(), r.data(), B, nq, nk, dk, dv,
                           dq.data(), dkey.data(), dval.data(), scratch);
  auto loss = [&] {
    nets::attention_forward(q.data(), k.data(), v.data(), mask, B, nq, nk, dk, dv, p.data(),
                            out.data());
    return dot(out.data(), r.data(), out.size());
  };
  check_grad(q.data(), dq.data(), q.size(), loss, "dq", 1e-2f, 2e-3, 2e-2, 100);
  check_grad(k.data(), dkey.data(), k.size(), loss, "dk", 1e-2f, 2e-3, 2e-2, 100);
  check_grad(v.data(), dval.data(), v.size(), loss, "dv", 1e-2f, 2e-3, 2e-2, 100);
  for (int t = 0; t < dk; ++t) EXPECT_EQ(dkey[1 * dk + t], 0.0f);  // absent key
}

TEST(Attention, NoPresentKeyGivesZeroOutput) {
  const float q[2] = {1, 2}, k[4] = {1, 0, 0, 1}, v[4] = {5, 6, 7, 8}, mask[2] = {0, 0};
  float p[2], out[2];
  nets::attention_forward(q, k, v, mask, 1, 1, 2, 2, 2, p, out);
  EXPECT_EQ(out[0], 0.0f);
  EXPECT_EQ(out[1], 0.0f);
}

TEST(MaskedMean, AveragesPresentRowsAndBackwardMatches) {
  const int B = 2, n = 3, d = 2;
  float x[B * n * d] = {1, 2, 3, 4, 100, 100, 5, 6, 7, 8, 9, 10};
  const float mask[B * n] = {1, 1, 0, 1, 1, 1};
  float y[B * d];
  nets::masked_mean(x, mask, B, n, d, y);
  EXPECT_FLOAT_EQ(y[0], 2.0f);
  EXPECT_FLOAT_EQ(y[1], 3.0f);
  EXPECT_FLOAT_EQ(y[2], 7.0f);
  float r[B * d] = {0.3f, -0.7f, 0.2f, 0.9f}, dx[B * n * d];
  nets::masked_mean_backward(r, mask, B, n, d, dx, false);
  auto loss = [&] {
    nets::masked_mean(x, mask, B, n, d, y);
    return dot(y, r, B * d);
  };
  check_grad(x, dx, B * n * d, loss, "dx");
}

TEST(Upsample, NearestAndBackwardSumsFourChildren) {
  engine::Rng rng = engine::Rng::from_seed(5);
  std::vector<float> x(2 * 3 * 3 * 2), y(2 * 6 * 6 * 2), r(y.size()), dx(x.size());
  fill_uniform(x.data(), x.size(), rng);
  fill_uniform(r.data(), r.size(), rng);
  nets::upsample2x(x.data(), 2, 3, 3, 2, y.data());
  EXPECT_EQ(y[((1 * 6 + 5) * 6 + 4) * 2 + 1], x[((1 * 3 + 2) * 3 + 2) * 2 + 1]);
  nets::upsample2x_backward(r.data(), 2, 3, 3, 2, dx.data());
  auto loss = [&] {
    nets::upsample2x(x.data(), 2, 3, 3, 2, y.data());
    return dot(y.data(), r.data(), y.size());
  };
  check_grad(x.data(), dx.data(), x.size(), loss, "dx");
}

TEST(Hadamard, ProductAndGradients) {
  float a[3] = {1, 2, 3}, b[3] = {4, -5, 6}, y[3], dy[3] = {1, 1, 2}, da[3] = {}, db[3] = {};
  nets::hadamard(a, b, 3, y);
  EXPECT_EQ(y[1], -10.0f);
  nets::hadamard_backward(a, b, dy, 3, da, db);
  EXPECT_EQ(da[2], 12.0f);
  EXPECT_EQ(db[2], 6.0f);
}

TEST(ConcatRows, RoundTripsThroughSplit) {
  const float a[4] = {1, 2, 3, 4}, b[2] = {9, 8};
  const float* parts[2] = {a, b};
  const int widths[2] = {2, 1};
  float y[6];
  nets::concat_rows(parts, widths, 2, 2, y);
  const float expect[6] = {1, 2, 9, 3, 4, 8};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(y[i], expect[i]);
  float ga[4] = {}, gb[2] = {};
  float* grads[2] = {ga, gb};
  nets::split_rows_grad(y, grads, widths, 2, 2, false);
  EXPECT_EQ(ga[3], 4.0f);
  EXPECT_EQ(gb[1], 8.0f);
}

}  // namespace
