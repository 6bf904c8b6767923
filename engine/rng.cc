#include "engine/rng.h"

#include <cmath>

#include "engine/detmath.h"

namespace engine {

namespace {
inline std::uint64_t rotl(std::uint64_t x, int k) {
  return (x << k) | (x >> (64 - k));
}
}  // namespace

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

Rng Rng::from_seed(std::uint64_t seed) {
  Rng r;
  std::uint64_t sm = seed;
  for (auto& w : r.s) w = splitmix64(sm);
  return r;
}

Rng Rng::from_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t sm = stream ^ 0xD1B54A32D192ED03ull;
  return from_seed(seed ^ splitmix64(sm));
}

std::uint64_t Rng::next_u64() {
  const std::uint64_t result = rotl(s[1] * 5, 7) * 9;
  const std::uint64_t t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotl(s[3], 45);
  return result;
}

std::uint32_t Rng::below(std::uint32_t n) {
  if (n == 0) return 0;
  std::uint64_t m = static_cast<std::uint64_t>(next_u32()) * n;
  std::uint32_t low = static_cast<std::uint32_t>(m);
  if (low < n) {
    const std::uint32_t threshold = (0u - n) % n;
    while (low < threshold) {
      m = static_cast<std::uint64_t>(next_u32()) * n;
      low = static_cast<std::uint32_t>(m);
    }
  }
  return static_cast<std::uint32_t>(m >> 32);
}

double Rng::normal() {
  // Box-Muller, first output only: keeps the state advance fixed at two draws.
  double u1 = uniform01();
  const double u2 = uniform01();
  if (u1 < 0x1.0p-53) u1 = 0x1.0p-53;
  const double r = std::sqrt(-2.0 * detmath::log(u1));  // sqrt is IEEE-exact
  return r * detmath::cos(2.0 * detmath::kPi * u2);
}

}  // namespace engine
