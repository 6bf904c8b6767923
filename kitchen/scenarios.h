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
// must fail cleanly). With interact_bias > 0, that fraction of steps instead applies a
// uniformly drawn interaction to a uniformly drawn visible object within reach (if any):
// stress tests use it so that Put, Slice, Open... succeed often. Its RNG is separate from
// the kitchen's (d.rng).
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
  float interact_bias = 0.0f;   // fraction of reachable-target interaction steps
  static RandomPolicy from_seed(std::uint64_t seed, float interact_bias = 0.0f);
  std::uint64_t next_episode_seed();
  Action draw(const Data& d);                  // uniform over the 16 types (bias ignored)
  Action draw(const Model& m, const Data& d);  // honours interact_bias
};

struct RandomStepStats {
  std::uint64_t steps = 0, episodes = 0, successes = 0, failed_actions = 0;
};

// One random action; when the episode is over, resets with the policy's next episode seed.
StepResult random_step(const Model& m, Data& d, RandomPolicy& pol,
                       RandomStepStats* stats = nullptr);

}  // namespace kitchen
