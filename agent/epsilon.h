// Exploration schedule: epsilon annealed linearly from `start` to `end` over the first
// `fraction` of the step budget, then held (the paper's table gives only "[1, .1]").
//
//   agent::EpsilonSchedule e;                       // 1 -> 0.1 over the first 40% of steps
//   float eps = agent::epsilon_at(e, step, total_steps);
#pragma once

#include <cstdint>

namespace agent {

struct EpsilonSchedule {
  float start = 1.0f;
  float end = 0.1f;
  float fraction = 0.4f;  // of the training budget (docs/agent.md "Exploration")
};

inline float epsilon_at(const EpsilonSchedule& e, std::uint64_t step, std::uint64_t total) {
  const double span = static_cast<double>(total) * e.fraction;
  if (span <= 0.0 || static_cast<double>(step) >= span) return e.end;
  const double t = static_cast<double>(step) / span;
  return static_cast<float>(e.start + (e.end - e.start) * t);
}

}  // namespace agent
