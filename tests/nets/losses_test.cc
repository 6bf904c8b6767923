#include "nets/losses.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/nets/grad_check.h"

namespace {

using nets_test::check_grad;
using nets_test::fill_uniform;

TEST(Mse, ValueAndGradient) {
  float p[3] = {1, 2, 3}, t[3] = {0, 2, 5}, d[3];
  EXPECT_FLOAT_EQ(nets::mse(p, t, 3, d), (1.0f + 0.0f + 4.0f) / 3.0f);
  auto loss = [&] { return static_cast<double>(nets::mse(p, t, 3, nullptr)); };
  check_grad(p, d, 3, loss, "dpred");
}

TEST(SoftmaxXent, MatchesLogSoftmaxAndFiniteDifferences) {
  engine::Rng rng = engine::Rng::from_seed(7);
  std::vector<float> s(21), d(21);
  fill_uniform(s.data(), s.size(), rng, -0.01f, 0.01f);
  const float tau = 5e-3f;
  // no logit reaches the cap here: the hard mode is exactly log-softmax
  const float l = nets::softmax_xent(s.data(), 21, 4, tau, nets::kLogitCap, d.data(), 1.0f,
                                     nets::CapMode::kHard);
  double mx = -1e30, sum = 0;
  for (float v : s) mx = std::max(mx, static_cast<double>(v) / tau);
  for (float v : s) sum += std::exp(static_cast<double>(v) / tau - mx);
  EXPECT_NEAR(l, mx + std::log(sum) - s[4] / tau, 1e-4);
  auto loss = [&] {
    return static_cast<double>(nets::softmax_xent(s.data(), 21, 4, tau, nets::kLogitCap, nullptr,
                                                  1.0f, nets::CapMode::kHard));
  };
  check_grad(s.data(), d.data(), s.size(), loss, "ds", 1e-5f, 2e-2, 2e-2);
}

TEST(SoftmaxXent, CapClampsLogitsAndBlocksTheirGradient) {
  // tau = 1e-3: s = 0.2 -> logit 200 > 85 (capped); s = 0.05 -> 50 (free).
  float s[3] = {0.2f, 0.05f, 0.3f}, d[3];
  const float l = nets::softmax_xent(s, 3, 1, 1e-3f, 85.0f, d, 1.0f, nets::CapMode::kHard);
  // logits (85, 50, 85): loss = log(2 e^85 + e^50) - 50
  EXPECT_NEAR(l, 85.0 + std::log(2.0 + std::exp(-35.0)) - 50.0, 1e-4);
  EXPECT_EQ(d[0], 0.0f);
  EXPECT_EQ(d[2], 0.0f);
  EXPECT_LT(d[1], 0.0f);  // raising the target's free logit lowers the loss
  // without the cap the same inputs give a different, finite loss
  const float l_free =
      nets::softmax_xent(s, 3, 1, 1e-3f, 1e30f, nullptr, 1.0f, nets::CapMode::kHard);
  EXPECT_NEAR(l_free, 300.0 + std::log(1.0 + std::exp(-100.0) + std::exp(-250.0)) - 50.0, 1e-3);
}

TEST(SoftmaxXent, SoftCapIsTanhAndKeepsEveryGradient) {
  // tau = 1e-3: logits 200, 50, 300 -> 85 tanh(x / 85)
  float s[3] = {0.2f, 0.05f, 0.3f}, d[3];
  const float l = nets::softmax_xent(s, 3, 1, 1e-3f, 85.0f, d);  // kSoft is the default
  double c[3], mx = -1e30, sum = 0;
  for (int j = 0; j < 3; ++j) {
    c[j] = 85.0 * std::tanh(s[j] / 1e-3 / 85.0);
    mx = std::max(mx, c[j]);
  }
  for (double v : c) sum += std::exp(v - mx);
  EXPECT_NEAR(l, mx + std::log(sum) - c[1], 1e-4);
  EXPECT_GT(d[0], 0.0f);  // capped negatives still get pushed down ...
  EXPECT_GT(d[2], 0.0f);
  EXPECT_LT(d[1], 0.0f);  // ... and the target up
  // no logit exceeds the bound, and far below it the soft cap is the identity
  float tiny[2] = {1e-6f, -1e-6f}, dt[2];
  const float lt = nets::softmax_xent(tiny, 2, 0, 1e-3f, 85.0f, dt);
  EXPECT_NEAR(lt, std::log(1.0 + std::exp(-2e-3)), 1e-6);
  std::vector<float> r(21), dr(21);
  engine::Rng rng = engine::Rng::from_seed(17);
  fill_uniform(r.data(), r.size(), rng, -0.2f, 0.2f);
  auto loss = [&] { return nets::softmax_xent(r.data(), 21, 3, 2e-3f, 85.0f, nullptr); };
  loss();
  nets::softmax_xent(r.data(), 21, 3, 2e-3f, 85.0f, dr.data());
  check_grad(r.data(), dr.data(), r.size(), loss, "ds", 1e-5f, 2e-2, 2e-2);
}

TEST(Vae, KlAndReparameterizationGradients) {
  engine::Rng rng = engine::Rng::from_seed(8);
  std::vector<float> mu(10), lv(10), dmu(10, 0.f), dlv(10, 0.f);
  fill_uniform(mu.data(), 10, rng);
  fill_uniform(lv.data(), 10, rng);
  double ref = 0;
  for (int i = 0; i < 10; ++i) ref += -0.5 * (1 + lv[i] - mu[i] * mu[i] - std::exp(lv[i]));
  EXPECT_NEAR(nets::kl_unit_gaussian(mu.data(), lv.data(), 10, dmu.data(), dlv.data()), ref, 1e-5);
  auto kl = [&] {
    return static_cast<double>(nets::kl_unit_gaussian(mu.data(), lv.data(), 10, nullptr, nullptr));
  };
  check_grad(mu.data(), dmu.data(), 10, kl, "dmu");
  check_grad(lv.data(), dlv.data(), 10, kl, "dlogvar");

  // z = mu + exp(lv/2) eps with eps fixed; loss = sum(z * r)
  std::vector<float> eps(10), z(10), r(10), gmu(10, 0.f), glv(10, 0.f);
  fill_uniform(r.data(), 10, rng);
  engine::Rng noise = engine::Rng::from_seed(9);
  nets::reparameterize(mu.data(), lv.data(), 10, noise, eps.data(), z.data());
  nets::reparameterize_backward(lv.data(), eps.data(), r.data(), 10, gmu.data(), glv.data());
  auto loss = [&] {
    double s = 0;
    for (int i = 0; i < 10; ++i) s += (mu[i] + std::exp(0.5 * lv[i]) * eps[i]) * r[i];
    return s;
  };
  check_grad(mu.data(), gmu.data(), 10, loss, "dmu");
  check_grad(lv.data(), glv.data(), 10, loss, "dlogvar");
  // same rng state -> same noise
  engine::Rng again = engine::Rng::from_seed(9);
  std::vector<float> eps2(10), z2(10);
  nets::reparameterize(mu.data(), lv.data(), 10, again, eps2.data(), z2.data());
  EXPECT_EQ(z, z2);
}

}  // namespace
