// Seeded random-policy runs shared by tests, benchmarks and fuzzers.
#include "kitchen/scenarios.h"

#include "kitchen/step.h"
#include "kitchen/visibility.h"

namespace kitchen {

RandomPolicy RandomPolicy::from_seed(std::uint64_t seed, float interact_bias) {
  return RandomPolicy{engine::Rng::from_seed(seed, 0x706f6c696379ull /* "policy" */), seed,
                      interact_bias};
}

std::uint64_t RandomPolicy::next_episode_seed() {
  return engine::splitmix64(episode_seeds);
}

Action RandomPolicy::draw(const Data& d) {
  const auto type = static_cast<std::uint8_t>(rng.below(kNumActionTypes));
  const auto target =
      static_cast<std::uint8_t>(rng.below(static_cast<std::uint32_t>(d.visible.size()) + 1));
  return Action{type, target};
}

Action RandomPolicy::draw(const Model& m, const Data& d) {
  if (interact_bias <= 0.0f || rng.uniform01f() >= interact_bias) return draw(d);
  int reachable[kMaxVisible];
  int n = 0;
  for (int k = 0; k < static_cast<int>(d.visible.size()); ++k)
    if (eye_distance(m, d, d.visible[k]) <= kMaxInteractDist) reachable[n++] = k;
  if (n == 0) return draw(d);
  const auto type = static_cast<std::uint8_t>(kNumNavActions + rng.below(kNumInteractions));
  return Action{type,
                static_cast<std::uint8_t>(reachable[rng.below(static_cast<std::uint32_t>(n))])};
}

StepResult random_step(const Model& m, Data& d, RandomPolicy& pol, RandomStepStats* stats) {
  if (d.done) {
    reset(m, d, pol.next_episode_seed());
    if (stats != nullptr) ++stats->episodes;
  }
  const StepResult r = step(m, d, pol.draw(m, d));
  if (stats != nullptr) {
    ++stats->steps;
    stats->successes += r.success ? 1 : 0;
    stats->failed_actions += r.action_ok ? 0 : 1;
  }
  return r;
}

}  // namespace kitchen
