// Params: every trainable float of a network in one parameter arena, flat.
//
//   nets::Params p;
//   nets::ParamRef w = nets::reserve(p, 512 * 64, "attn.wq");   // while building the model
//   nets::finalize(p);                      // one arena: values, grads, Adam m and v
//   nets::init_uniform(p, w, bound, rng);   // deterministic init from engine::Rng
//   float* wv = nets::value(p, w);  float* wg = nets::grad(p, w);
//   nets::zero_grad(p);  ...backward...  nets::clip_grad_norm(p, 0.076f);
//   nets::adam_step(p, state, cfg);  nets::soft_update(target, p, 0.00067f);
//
// Why flat: the optimizer, clipping, Polyak updates, hashing and checkpoints are then
// loops over four contiguous arrays, in one fixed order, with no per-tensor bookkeeping
// in the hot path. Every tensor starts on a 16-float (64-byte) boundary.
#pragma once

#include <cstddef>
#include <cstdint>

#include "arena/arena.h"
#include "arena/fixed_vector.h"
#include "engine/rng.h"

namespace nets {

// Named tensors per network: the largest model (paper preset + all heads) declares ~80.
// Past it reserve() throws arena::CapacityError naming this constant.
inline constexpr std::size_t kMaxParamTensors = 192;

struct ParamRef {
  std::uint32_t offset = 0;  // in floats, from the start of the flat arrays
  std::uint32_t size = 0;    // in floats
};

struct ParamInfo {
  char name[40];
  ParamRef ref;
};

struct Params {
  arena::Arena arena;  // holds w, g, m, v: 4 x total floats
  float* w = nullptr;  // values
  float* g = nullptr;  // gradients (accumulated by backward passes)
  float* m = nullptr;  // Adam first moments
  float* v = nullptr;  // Adam second moments
  std::size_t total = 0;
  bool finalized = false;
  arena::FixedVector<ParamInfo, kMaxParamTensors> tensors;
};

ParamRef reserve(Params& p, std::size_t size, const char* name);
void finalize(Params& p);  // allocates the arena; all values/moments zero

inline float* value(Params& p, ParamRef r) {
  return p.w + r.offset;
}
inline const float* value(const Params& p, ParamRef r) {
  return p.w + r.offset;
}
inline float* grad(Params& p, ParamRef r) {
  return p.g + r.offset;
}

// PyTorch's default Linear/Conv2d init (kaiming_uniform with a = sqrt(5)) is
// U(-1/sqrt(fan_in), 1/sqrt(fan_in)) for weights and biases; we draw it from engine::Rng
// as lo + (hi - lo) * uniform01f(), tensor by tensor in declaration order.
void init_uniform(Params& p, ParamRef r, float bound, engine::Rng& rng);

void zero_grad(Params& p);
void copy_values(Params& dst, const Params& src);  // same layout required

// Adam with PyTorch 1.13 semantics (torch.optim.Adam, amsgrad=False, weight_decay=0):
//   m = b1 m + (1 - b1) g;  v = b2 v + (1 - b2) g^2;
//   p -= (lr / (1 - b1^t)) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)
// with b1^t, b2^t and the corrections computed in double, the element updates in float.
struct AdamConfig {
  float lr = 1.8e-5f;  // paper appendix table: DQN learning rate
  double beta1 = 0.9, beta2 = 0.999;
  float eps = 1e-8f;
};
struct AdamState {
  std::uint64_t step = 0;
  double beta1_pow = 1.0, beta2_pow = 1.0;  // b^t by repeated products (no pow)
};
void adam_step(Params& p, AdamState& s, const AdamConfig& cfg);

// torch.nn.utils.clip_grad_norm_(params, max_norm): total = ||all grads||_2 (accumulated
// in double here), coef = max_norm / (total + 1e-6), grads *= min(coef, 1) — always
// multiplied, as PyTorch does. Returns the total norm before clipping.
double clip_grad_norm(Params& p, float max_norm);
// The same over several parameter sets at once (e.g. DQN + auxiliary head): one joint norm.
double clip_grad_norm(Params* const* sets, int n, float max_norm);

// Polyak averaging, rlkit's soft_update_from_to: target = target * (1 - tau) + source * tau.
void soft_update(Params& target, const Params& source, float tau);

// Hash of the parameter values (and, with moments, of g/m/v too).
std::uint64_t hash_values(const Params& p);
std::uint64_t hash_all(const Params& p);

}  // namespace nets
