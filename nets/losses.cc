#include "nets/losses.h"

#include <algorithm>
#include <cmath>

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

double softmax_xent(const float* s, int n, int target, float temperature, float cap, float* ds,
                    float scale) {
  // logits in double: s / temperature can be ~1e4 before the cap.
  double mx = -INFINITY;
  for (int j = 0; j < n; ++j)
    mx = std::max(mx, std::min(static_cast<double>(s[j]) / temperature, static_cast<double>(cap)));
  double sum = 0.0;
  for (int j = 0; j < n; ++j) {
    const double l = std::min(static_cast<double>(s[j]) / temperature, static_cast<double>(cap));
    sum += engine::detmath::exp(l - mx);
  }
  const double lse = mx + engine::detmath::log(sum);
  const double lt =
      std::min(static_cast<double>(s[target]) / temperature, static_cast<double>(cap));
  if (ds != nullptr) {
    for (int j = 0; j < n; ++j) {
      const double raw = static_cast<double>(s[j]) / temperature;
      const double l = std::min(raw, static_cast<double>(cap));
      double g = engine::detmath::exp(l - lse) - (j == target ? 1.0 : 0.0);
      if (raw > cap) g = 0.0;  // clamped: no gradient through the cap
      ds[j] = static_cast<float>(scale * g / temperature);
    }
  }
  return lse - lt;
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
