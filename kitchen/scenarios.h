// Shared scenarios for tests, benchmarks and fuzzers: seeded random-policy runs.
//
//   kitchen::Model m = kitchen::build_model(kitchen::TaskId::MakeSalad, {});
//   kitchen::Data d;
//   kitchen::RandomPolicy pol = kitchen::RandomPolicy::from_seed(3);
//   kitchen::reset(m, d, pol.next_episode_seed());
//   for (int k = 0; k < 1000; ++k) kitchen::random_step(m, d, pol);   // resets when done
//
// The policy draws the action type uniformly over all 16 types and the target uniformly over
// d.visible.size() + 1 indices (so one draw in that many is an out-of-range target, which
// must fail cleanly). Its RNG is separate from the kitchen's (d.rng).
#pragma once

#include <cstdint>

#include "engine/rng.h"
#include "kitchen/action.h"
#include "kitchen/data.h"
#include "kitchen/model.h"

namespace kitchen {

struct RandomPolicy {
  engine::Rng rng;
  std::uint64_t episode_seeds;  // SplitMix state for episode seeds
  static RandomPolicy from_seed(std::uint64_t seed);
  std::uint64_t next_episode_seed();
  Action draw(const Data& d);
};

struct RandomStepStats {
  std::uint64_t steps = 0, episodes = 0, successes = 0, failed_actions = 0;
};

// One random action; when the episode is over, resets with the policy's next episode seed.
StepResult random_step(const Model& m, Data& d, RandomPolicy& pol,
                       RandomStepStats* stats = nullptr);

}  // namespace kitchen
