// One training run in memory, shared by the loop (train.cc), its checkpoint
// (run_checkpoint.cc) and the slim checkpoint's memory rebuild (slim_checkpoint.cc).
// Internal to agent/: the public API is agent/train.h.
//
//   agent::Run run;
//   agent::build_run(run, config);     // learner, kitchens, buffers, seeded loop state
//   agent::start_episode(run);
//   agent::StepReport s = agent::train_step(run);  // act, step, store, maybe one update
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "agent/agents.h"
#include "agent/env.h"
#include "agent/episode_log.h"
#include "agent/learner.h"
#include "agent/memory.h"
#include "agent/train_config.h"
#include "engine/rng.h"
#include "kitchen/trace.h"

namespace agent {

// Everything of the loop that is not in the learner, the env or the experience memory: one list for
// save, load and hash. X(name, type, since): `since` is the run-checkpoint version that added
// the field (an older checkpoint does not hold it, and reads it as 0).
// clang-format off
#define LK_TRAIN_STATE(X)                                                              \
  X(step, std::uint64_t, 1)            /* env steps taken */                          \
  X(episodes, std::uint64_t, 1)        /* training episodes finished */               \
  X(successes, std::uint64_t, 1)       /* ... of which successful */                  \
  X(episode_seeds, std::uint64_t, 1)   /* splitmix state: one seed per episode */     \
  X(explore, engine::Rng, 1)           /* epsilon-greedy draws */                     \
  X(episode_start, std::uint64_t, 1)   /* memory seq of the episode's first frame */  \
  X(episode_return, double, 1)                                                        \
  X(loss_sum, double, 1)               /* since the last metrics row */               \
  X(aux_sum, double, 1)                                                               \
  X(loss_n, std::uint64_t, 1)                                                         \
  X(evals, std::uint64_t, 1)           /* metrics rows written */                     \
  X(max_eval_success, double, 1)                                                      \
  X(last_eval_success, double, 1)                                                     \
  X(seconds, double, 1)                /* wall time spent training (not evaluating) */ \
  X(logged_episodes, std::uint64_t, 1) /* records in OUT/episodes.bin at the checkpoint */ \
  X(first_success_step, std::uint64_t, 12) /* step at which the first success ended (0: none) */
// clang-format on

struct TrainState {
#define LK_X(name, T, since) T name{};
  LK_TRAIN_STATE(LK_X)
#undef LK_X
};

struct Run {
  TrainConfig cfg;
  AgentSpec spec{};
  kitchen::TaskId task{};
  Env env, eval_env;
  std::unique_ptr<nets::ThreadPool> pool;  // the learner's threads (none for one thread)
  std::unique_ptr<Learner> learner;
  ExperienceMemory main, sil;
  TrainState st;
  // training-episode log OUT/episodes.bin (kitchen/trace.h; set only when cfg.out is)
  std::unique_ptr<EpisodeLog> episodes;
};

// The learner of a run configuration: the preset's networks at the run's patch size, the
// run's seed, and its learning settings (lr, target tau, q-init, model temperature, SIL
// bound). Training, the policy and the probe all build their learner here.
std::unique_ptr<Learner> make_learner(const TrainConfig& c);

// Resolves update_every 0 to the preset's default, validates (std::invalid_argument) and
// allocates everything; the loop state starts at step 0 with the seed's generators.
void build_run(Run& run, const TrainConfig& config);
// Runs the learner's products on `threads` threads (a pool owned by the run; 1: none).
void use_threads(Run& run, int threads);
// Resets the training kitchen with the next episode seed and opens its memory episode.
void start_episode(Run& run);

// What one train_step did.
struct StepReport {
  float epsilon = 0;  // of the action taken
  kitchen::StepResult result;
  bool updated = false;             // a gradient step followed the env step ...
  UpdateStats update;               // ... with these statistics
  double update_seconds = 0;        // its wall time
  std::uint64_t update_allocs = 0;  // its malloc-level allocations (arena/alloc_counter.h)
};
// One env step of the training loop: an epsilon-greedy action (logged when the run has an
// episode log), the kitchen step, the memory push; at the end of an episode its log
// record, the SIL copy of a success and the next episode; then, from learn_start on, one
// update every update_every steps (its losses summed into the state for the next row).
// Shared by the loop and bench_train, so the bench times the loop's own body.
StepReport train_step(Run& run);

// The trace header of the run's episode log, and the log opened keeping its first `keep`
// records (kitchen/trace.h).
EpisodeLogHeader episode_log_header(const Run& run);
// How a run opens OUT/episodes.bin: a fresh run starts it; a resumed one keeps the `keep`
// records its checkpoint counts (a missing or damaged log is refused; what is cut is said
// in one line on stderr); Restart starts a new log at the checkpoint, for a resume whose
// log is lost (refused when one exists).
enum class LogOpen { Fresh, Resume, Restart };
void open_episode_log(Run& run, LogOpen how, std::uint32_t keep);

std::string join(const std::string& dir, const char* name);
double now_seconds();  // a steady clock, for the rows' steps/s and the benches
// Creates dir and its parents; throws FormatError when it is not a directory after.
void make_dir(const std::string& dir);

}  // namespace agent
