// Rng: xoshiro256** seeded through SplitMix64; the only source of randomness in loadkit.
//
//   engine::Rng rng = engine::Rng::from_seed(42);   // state is 4 x u64, plain data
//   float u = rng.uniform01f();                      // [0, 1), 24 random bits
//   uint32_t k = rng.below(n);                       // unbiased in [0, n)
//   double g = rng.normal();                         // Box-Muller on detmath
//
// One generator per episode and one per learner; its state lives inside the owner's
// Data so that hashing the Data covers it. Never use std::*_distribution: their output
// differs between standard libraries.
#pragma once

#include <cstdint>

namespace engine {

struct Rng {
  std::uint64_t s[4];

  static Rng from_seed(std::uint64_t seed);
  // Independent stream for a sub-purpose: the seed mixed with a stream tag.
  static Rng from_seed(std::uint64_t seed, std::uint64_t stream);

  std::uint64_t next_u64();
  std::uint32_t next_u32() { return static_cast<std::uint32_t>(next_u64() >> 32); }
  // Uniform in [0, n) by Lemire's multiply-and-reject; n == 0 returns 0.
  std::uint32_t below(std::uint32_t n);
  float uniform01f() { return static_cast<float>(next_u64() >> 40) * 0x1.0p-24f; }
  double uniform01() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  float uniformf(float lo, float hi) { return lo + (hi - lo) * uniform01f(); }
  double normal();  // mean 0, variance 1
};

// SplitMix64 step: also used to derive seeds (episode seeds from a run seed).
std::uint64_t splitmix64(std::uint64_t& state);

}  // namespace engine
