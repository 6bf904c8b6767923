// Exploration schedule: epsilon annealed linearly from `start` to `end` over the first
// `fraction` of the step budget, then held (the paper's table gives only "[1, .1]").
//
//   agent::EpsilonSchedule e;                       // 1 -> 0.1 over the first 40% of steps
//   float eps = agent::epsilon_at(e, step, total_steps);
//   float eps = agent::epsilon_since(e, step, total_steps, anchored, first_success_step);
#pragma once

#include <cstdint>

namespace agent {

struct EpsilonSchedule {
  float start = 1.0f;
  float end = 0.1f;
  float fraction = 0.4f;  // of the training budget (docs/agent.md "Learning")
};

inline float epsilon_at(const EpsilonSchedule& e, std::uint64_t step, std::uint64_t total) {
  const double span = static_cast<double>(total) * e.fraction;
  if (span <= 0.0 || static_cast<double>(step) >= span) return e.end;
  const double t = static_cast<double>(step) / span;
  return static_cast<float>(e.start + (e.end - e.start) * t);
}

// With the clock anchored at the first success (TrainConfig::epsilon_from_first_success):
// epsilon stays at e.start while no training episode has succeeded (first_success == 0),
// then anneals over the same span, counted from the step at which that episode ended.
inline float epsilon_since(const EpsilonSchedule& e, std::uint64_t step, std::uint64_t total,
                           bool anchored, std::uint64_t first_success) {
  if (!anchored) return epsilon_at(e, step, total);
  if (first_success == 0 || step < first_success) return e.start;
  return epsilon_at(e, step - first_success, total);
}

}  // namespace agent
