#include "nets/params.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "engine/hash.h"

namespace nets {

namespace {
constexpr std::size_t kTensorAlignFloats = arena::kAlign / sizeof(float);
}

ParamRef reserve(Params& p, std::size_t size, const char* name) {
  if (p.finalized) throw std::logic_error("nets::reserve after finalize");
  ParamInfo info{};
  std::snprintf(info.name, sizeof info.name, "%s", name);
  info.ref.offset = static_cast<std::uint32_t>(p.total);
  info.ref.size = static_cast<std::uint32_t>(size);
  p.tensors.push_back(info);  // past kMaxParamTensors: arena::CapacityError
  p.total += (size + kTensorAlignFloats - 1) / kTensorAlignFloats * kTensorAlignFloats;
  return info.ref;
}

void finalize(Params& p) {
  if (p.finalized) return;
  std::size_t n = p.total == 0 ? kTensorAlignFloats : p.total;
  p.arena.init(4 * n * sizeof(float) + 4 * arena::kAlign, "nets params");
  p.w = LK_ALLOC_ZEROED(p.arena, float, n);
  p.g = LK_ALLOC_ZEROED(p.arena, float, n);
  p.m = LK_ALLOC_ZEROED(p.arena, float, n);
  p.v = LK_ALLOC_ZEROED(p.arena, float, n);
  p.finalized = true;
}

void init_uniform(Params& p, ParamRef r, float bound, engine::Rng& rng) {
  float* w = value(p, r);
  for (std::uint32_t i = 0; i < r.size; ++i) w[i] = rng.uniformf(-bound, bound);
}

void zero_grad(Params& p) {
  std::memset(p.g, 0, p.total * sizeof(float));
}

void copy_values(Params& dst, const Params& src) {
  if (dst.total != src.total) throw std::runtime_error("nets::copy_values: layouts differ");
  std::memcpy(dst.w, src.w, src.total * sizeof(float));
}

void adam_step(Params& p, AdamState& s, const AdamConfig& cfg) {
  s.step += 1;
  s.beta1_pow *= cfg.beta1;
  s.beta2_pow *= cfg.beta2;
  const double bc1 = 1.0 - s.beta1_pow;
  const double bc2 = 1.0 - s.beta2_pow;
  const float step_size = static_cast<float>(cfg.lr / bc1);
  const float bc2_sqrt = static_cast<float>(std::sqrt(bc2));
  const float b1 = static_cast<float>(cfg.beta1), b2 = static_cast<float>(cfg.beta2);
  const float a1 = static_cast<float>(1.0 - cfg.beta1), a2 = static_cast<float>(1.0 - cfg.beta2);
  float* w = p.w;
  const float* g = p.g;
  float* m = p.m;
  float* v = p.v;
  const std::size_t n = p.total;
  for (std::size_t i = 0; i < n; ++i) {
    const float gi = g[i];
    const float mi = m[i] * b1 + gi * a1;
    const float vi = v[i] * b2 + (gi * gi) * a2;
    m[i] = mi;
    v[i] = vi;
    const float denom = std::sqrt(vi) / bc2_sqrt + cfg.eps;
    w[i] -= step_size * (mi / denom);
  }
}

double clip_grad_norm(Params* const* sets, int n, float max_norm) {
  double ss = 0.0;
  for (int k = 0; k < n; ++k)
    for (std::size_t i = 0; i < sets[k]->total; ++i)
      ss += static_cast<double>(sets[k]->g[i]) * sets[k]->g[i];
  const double total = std::sqrt(ss);
  double coef = static_cast<double>(max_norm) / (total + 1e-6);
  if (coef > 1.0) coef = 1.0;
  const float c = static_cast<float>(coef);
  if (c == 1.0f) return total;  // g * 1 == g: the usual case (the norm is under the cap)
  for (int k = 0; k < n; ++k)
    for (std::size_t i = 0; i < sets[k]->total; ++i) sets[k]->g[i] *= c;
  return total;
}

double clip_grad_norm(Params& p, float max_norm) {
  Params* one = &p;
  return clip_grad_norm(&one, 1, max_norm);
}

void soft_update(Params& target, const Params& source, float tau) {
  if (target.total != source.total) throw std::runtime_error("nets::soft_update: layouts differ");
  const float keep = 1.0f - tau;
  for (std::size_t i = 0; i < source.total; ++i)
    target.w[i] = target.w[i] * keep + source.w[i] * tau;
}

std::uint64_t hash_values(const Params& p) {
  return engine::hash_bytes(p.w, p.total * 4);
}

std::uint64_t hash_all(const Params& p) {
  engine::Hasher h;
  h.add(p.w, p.total * 4);
  h.add(p.g, p.total * 4);
  h.add(p.m, p.total * 4);
  h.add(p.v, p.total * 4);
  return h.finish();
}

}  // namespace nets
