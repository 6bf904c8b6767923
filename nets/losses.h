// Losses with their gradients, and the Gaussian VAE pieces.
//
//   float l = nets::mse(pred, target, n, dpred);            // mean over n; dpred may be null
//   float c = nets::softmax_xent(logits, n, target, temperature, cap, dlogits);
//   nets::reparameterize(mu, logvar, n, rng, eps, z);      // z = mu + exp(logvar / 2) * eps
//   float kl = nets::kl_unit_gaussian(mu, logvar, n, dmu, dlogvar);
//
// exp/log are engine::detmath (double). Gradients are written (=), already scaled by the
// loss's own reduction, and multiplied by `scale` where a function takes one (a loss
// coefficient, or 1/batch for a batch mean).
#pragma once

#include <cstdint>

#include "engine/rng.h"

namespace nets {

// Paper appendix table, Attentive Object-Model: upper bound m on logits.
inline constexpr float kLogitCap = 85.0f;

// mean((pred - target)^2) over n; dpred = scale * 2 (pred - target) / n.
double mse(const float* pred, const float* target, std::int64_t n, float* dpred,
           float scale = 1.0f);

// How the paper's "upper-bound m" bounds a logit x = s / temperature (docs/nets.md):
//   kSoft: l = m tanh(x / m)  - smooth, every logit keeps a gradient (the default);
//   kHard: l = min(x, m)      - the literal clamp; a logit above m passes no gradient, and
//          at the paper's tau = 8.75e-5 training drives almost all logits there, where the
//          loss is flat (measured: docs/results.md).
enum class CapMode : std::uint8_t { kSoft = 0, kHard = 1 };

// Cross-entropy of softmax over n logits with the correct class `target`:
//   l_j = cap_mode(s_j / temperature);  loss = logsumexp(l) - l_target.
// ds_j = scale * (softmax(l)_j - [j == target]) * dl_j/dx_j / temperature.
double softmax_xent(const float* s, int n, int target, float temperature, float cap, float* ds,
                    float scale = 1.0f, CapMode mode = CapMode::kSoft);

// z = mu + exp(0.5 logvar) * eps with eps ~ N(0, 1) drawn from rng (Box-Muller, detmath);
// eps is kept for the backward pass.
void reparameterize(const float* mu, const float* logvar, std::int64_t n, engine::Rng& rng,
                    float* eps, float* z);
// Given dz: dmu = dz, dlogvar = dz * eps * 0.5 exp(0.5 logvar). Both added (+=).
void reparameterize_backward(const float* logvar, const float* eps, const float* dz, std::int64_t n,
                             float* dmu, float* dlogvar);

// KL(N(mu, exp(logvar)) || N(0, 1)) summed over n: -0.5 sum(1 + lv - mu^2 - exp(lv)).
// Gradients (scaled) are added to dmu, dlogvar when not null.
double kl_unit_gaussian(const float* mu, const float* logvar, std::int64_t n, float* dmu,
                        float* dlogvar, float scale = 1.0f);

}  // namespace nets
