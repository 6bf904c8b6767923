#include "nets/params.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

nets::Params make(std::size_t n, nets::ParamRef* r) {
  nets::Params p;
  *r = nets::reserve(p, n, "x");
  nets::finalize(p);
  return p;
}

TEST(Params, TensorsStartOn64ByteBoundaries) {
  nets::Params p;
  nets::ParamRef a = nets::reserve(p, 3, "a");
  nets::ParamRef b = nets::reserve(p, 5, "b");
  nets::finalize(p);
  EXPECT_EQ(a.offset, 0u);
  EXPECT_EQ(b.offset, 16u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(nets::value(p, b)) % 64, 0u);
  EXPECT_THROW(nets::reserve(p, 1, "late"), std::logic_error);
}

TEST(Adam, FirstStepMovesEachWeightByLearningRateAgainstTheGradient) {
  nets::Params p;
  nets::ParamRef r = nets::reserve(p, 4, "w");
  nets::finalize(p);
  const float g[4] = {0.5f, -2.0f, 1e-3f, 10.0f};
  for (int i = 0; i < 4; ++i) p.g[i] = g[i];
  nets::AdamState s;
  nets::AdamConfig cfg;
  cfg.lr = 0.01f;
  nets::adam_step(p, s, cfg);
  // step 1: m_hat = g, v_hat = g^2, update = lr * g / (|g| + eps)
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(p.w[i], -0.01 * g[i] / (std::fabs(g[i]) + 1e-8), 1e-7) << i;
  EXPECT_EQ(s.step, 1u);
  (void)r;
}

TEST(Adam, MatchesDoublePrecisionReferenceOverSteps) {
  nets::ParamRef r;
  nets::Params p = make(3, &r);
  double w[3] = {0.1, -0.2, 0.3}, m[3] = {}, v[3] = {};
  for (int i = 0; i < 3; ++i) p.w[i] = static_cast<float>(w[i]);
  nets::AdamState s;
  nets::AdamConfig cfg;
  cfg.lr = 1e-3f;
  for (int t = 1; t <= 20; ++t) {
    for (int i = 0; i < 3; ++i) {
      const double g = std::sin(t * (i + 1)) * 0.1;  // test-only reference
      p.g[i] = static_cast<float>(g);
      m[i] = 0.9 * m[i] + 0.1 * g;
      v[i] = 0.999 * v[i] + 0.001 * g * g;
      const double mh = m[i] / (1 - std::pow(0.9, t)), vh = v[i] / (1 - std::pow(0.999, t));
      w[i] -= 1e-3 * mh / (std::sqrt(vh) + 1e-8);
    }
    nets::adam_step(p, s, cfg);
  }
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p.w[i], w[i], 1e-6);
}

TEST(ClipGradNorm, ScalesToMaxNormOnlyWhenAbove) {
  nets::ParamRef r;
  nets::Params p = make(2, &r);
  p.g[0] = 3.0f;
  p.g[1] = 4.0f;
  EXPECT_DOUBLE_EQ(nets::clip_grad_norm(p, 1.0f), 5.0);
  EXPECT_NEAR(std::hypot(p.g[0], p.g[1]), 1.0, 1e-6);
  p.g[0] = 0.3f;
  p.g[1] = 0.4f;
  nets::clip_grad_norm(p, 1.0f);
  EXPECT_EQ(p.g[0], 0.3f);  // coefficient clamped to exactly 1
}

TEST(SoftUpdate, PolyakAverage) {
  nets::ParamRef r;
  nets::Params a = make(2, &r), b = make(2, &r);
  a.w[0] = 1.0f;
  b.w[0] = 3.0f;
  nets::soft_update(a, b, 0.25f);
  EXPECT_FLOAT_EQ(a.w[0], 1.5f);
}

}  // namespace
