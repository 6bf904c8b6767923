// Evaluation: epsilon-greedy episodes of a learner in a kitchen of its own, counted as
// the paper counts them (only finished episodes), during training or from a checkpoint.
//
//   agent::EvalResult e = agent::evaluate_checkpoint("runs/x/checkpoint.bin", 20, seed, 0.1f);
//   agent::EvalResult f = agent::run_eval(learner, env, /*frames=*/5000, 0, seed, 0.1f);
//   agent::ExploreStats s;   // where the episodes get to, stage by stage (explore_stats.h)
//   agent::evaluate_checkpoint("runs/x/checkpoint.bin", 200, seed, 0.1f, 1, &s);
#pragma once

#include <cstdint>
#include <string>

#include "agent/env.h"
#include "agent/episode_log.h"
#include "agent/explore_stats.h"
#include "agent/learner.h"
#include "kitchen/trace.h"

namespace agent {

struct EvalResult {
  std::uint64_t episodes = 0, successes = 0, frames = 0;
  double success_rate = 0, mean_return = 0;
};

// Runs `frames` evaluation frames (0: no limit) or `episodes_max` episodes (0: no limit)
// with epsilon-greedy actions from reset(SplitMix64 of `seed`), the epsilon draws from an
// Rng of `seed`; only finished episodes count (an episode cut by the frame budget is
// dropped, and is not logged). With a log, each finished episode is appended as an
// evaluation record of training step `step`. With `stages` (initialized for env's model),
// every frame and action is also counted there; the episodes are the same with or without.
EvalResult run_eval(Learner& L, Env& env, std::uint64_t frames, std::uint64_t episodes_max,
                    std::uint64_t seed, float epsilon, EpisodeLog* log = nullptr,
                    std::uint64_t step = 0, ExploreStats* stages = nullptr);

// `episodes` finished episodes of the checkpoint's agent in the kitchen it was trained in
// (`loadkit eval`), counted per stage of the task's script into `stages` when given
// (`loadkit eval --stages`). Throws std::invalid_argument for episodes outside [1, 1000000]
// or epsilon outside [0, 1], FormatError (one line) for a file that is not a checkpoint.
EvalResult evaluate_checkpoint(const std::string& checkpoint, std::uint64_t episodes,
                               std::uint64_t seed, float epsilon, int threads = 1,
                               ExploreStats* stages = nullptr);

}  // namespace agent
