#include "nets/losses.h"

#include <algorithm>
#include <cmath>

#include "arena/arena.h"
#include "engine/detmath.h"

namespace nets {

double mse(const float* pred, const float* target, std::int64_t n, float* dpred, float scale) {
  double acc = 0.0;
  const float k = scale * 2.0f / static_cast<float>(n);
  for (std::int64_t i = 0; i < n; ++i) {
    const float d = pred[i] - target[i];
    acc += static_cast<double>(d) * d;
    if (dpred != nullptr) dpred[i] = k * d;
  }
  return acc / static_cast<double>(n);
}

namespace {

// The capped logit and its derivative d l / d x for a raw logit x (see CapMode).
struct Capped {
  double l, dl;
};

Capped apply_cap(double x, double cap, CapMode mode) {
  if (mode == CapMode::kHard) return x > cap ? Capped{cap, 0.0} : Capped{x, 1.0};
  const double t = engine::detmath::tanh(x / cap);
  return {cap * t, 1.0 - t * t};
}

}  // namespace

double softmax_xent(const float* s, int n, int target, float temperature, float cap, float* ds,
                    float scale, CapMode mode) {
  // logits in double: s / temperature can be ~1e4 before the cap.
  constexpr int kMaxLogits = 256;  // the object model's K + 1 and OCN's rows fit
  if (n > kMaxLogits) arena::throw_capacity("softmax_xent: kMaxLogits", kMaxLogits);
  Capped c[kMaxLogits];
  double mx = -INFINITY;
  for (int j = 0; j < n; ++j) {
    c[j] = apply_cap(static_cast<double>(s[j]) / temperature, cap, mode);
    mx = std::max(mx, c[j].l);
  }
  double sum = 0.0;
  for (int j = 0; j < n; ++j) sum += engine::detmath::exp(c[j].l - mx);
  const double lse = mx + engine::detmath::log(sum);
  if (ds != nullptr) {
    for (int j = 0; j < n; ++j) {
      const double g = engine::detmath::exp(c[j].l - lse) - (j == target ? 1.0 : 0.0);
      ds[j] = static_cast<float>(scale * g * c[j].dl / temperature);
    }
  }
  return lse - c[target].l;
}

void reparameterize(const float* mu, const float* logvar, std::int64_t n, engine::Rng& rng,
                    float* eps, float* z) {
  for (std::int64_t i = 0; i < n; ++i) {
    eps[i] = static_cast<float>(rng.normal());
    z[i] = mu[i] + engine::detmath::expf(0.5f * logvar[i]) * eps[i];
  }
}

void reparameterize_backward(const float* logvar, const float* eps, const float* dz, std::int64_t n,
                             float* dmu, float* dlogvar) {
  for (std::int64_t i = 0; i < n; ++i) {
    dmu[i] += dz[i];
    dlogvar[i] += dz[i] * eps[i] * 0.5f * engine::detmath::expf(0.5f * logvar[i]);
  }
}

double kl_unit_gaussian(const float* mu, const float* logvar, std::int64_t n, float* dmu,
                        float* dlogvar, float scale) {
  double acc = 0.0;
  for (std::int64_t i = 0; i < n; ++i) {
    const float e = engine::detmath::expf(logvar[i]);
    acc += 1.0 + logvar[i] - static_cast<double>(mu[i]) * mu[i] - e;
    if (dmu != nullptr) dmu[i] += scale * mu[i];
    if (dlogvar != nullptr) dlogvar[i] += scale * 0.5f * (e - 1.0f);
  }
  return -0.5 * acc;
}

}  // namespace nets
