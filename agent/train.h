// The training loop: epsilon-greedy acting in the kitchen, replay and SIL buffer insertion, one
// gradient step every `update_every` environment steps, evaluation every `eval_every`
// steps, metrics.csv rows and atomic checkpoints; resumable to the bit.
//
//   agent::TrainConfig c;  c.task = "fill-cup";  c.agent = "load";  c.out = "runs/x";
//   agent::TrainResult r = agent::train(c);            // runs to c.steps, writes runs/x/*
//   agent::TrainResult r2 = agent::resume("runs/x");   // continues from checkpoint.bin
//   agent::resume("runs/x", {}, /*steps=*/1000000);    // ... to a longer budget
//   agent::install_stop_signals();  // SIGINT/SIGTERM: checkpoint at the current step, return
//
// Run directory: config.txt (the options, agent/train_config.h), metrics.csv (one row per
// evaluation, agent/metrics.h), checkpoint.bin (everything needed to continue,
// agent/run_checkpoint.h; agent/slim_checkpoint.h makes a slim copy), summary.txt (the
// final summary line), episodes.bin (every finished training and evaluation episode,
// kitchen/trace.h). Evaluation and evaluate_checkpoint: agent/evaluation.h.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "agent/train_config.h"

namespace agent {

struct TrainResult {
  std::uint64_t steps = 0, episodes = 0, successes = 0, updates = 0;
  double max_eval_success = 0, last_eval_success = 0;
  std::uint64_t weights_hash = 0;
  double seconds = 0;
  int stopped_by = 0;  // the signal that stopped the run before its budget, else 0
};

// Throws std::invalid_argument when c.out already holds a run (a checkpoint.bin): starting
// afresh there would truncate its metrics.csv and episodes.bin.
TrainResult train(const TrainConfig& c);
// Continues the run in run_dir from its checkpoint to its step budget, or to `steps` when
// given (a longer budget, e.g. train 250K then resume to 500K; epsilon then anneals over
// the new budget, so the run differs from one trained with that budget from the start).
// `progress` as TrainConfig::progress (it is not part of the checkpoint). The run's
// episodes.bin must hold the records its checkpoint counts (agent/episode_log.h): a missing
// or damaged log is refused before any file changes. new_episode_log: the log is gone and
// a new one starts at the checkpoint (refused when a log exists); such a run can be slimmed
// once its buffers' oldest frames are younger than the new log.
// `threads` as TrainConfig::threads.
TrainResult resume(const std::string& run_dir,
                   const std::function<void(std::uint64_t)>& on_step = {}, std::uint64_t steps = 0,
                   bool progress = true, int threads = 1, bool new_episode_log = false);

// Makes SIGINT and SIGTERM stop train() and resume() cleanly: the loop finishes the env
// step (or evaluation) it is in, writes checkpoint.bin at that step - between metrics
// rows too, so a stopped run loses nothing - and returns with TrainResult::stopped_by set
// and no summary.txt; resume() then continues to the bit, as after a row's checkpoint.
// Each signal's handler is reset when it fires, so a second Ctrl-C ends the process at
// once (the checkpoint on disk stays the previous one: it is renamed into place whole).
// A signal that is ignored when it is called (a shell's background job and SIGINT) stays so.
void install_stop_signals();

// Speed of the training loop as configured (acting + stepping + rendering + memory +
// updates every c.update_every steps), after c.learn_start warm-up steps; no evaluation.
// It runs the loop's own step (agent/run.h train_step).
struct TrainBench {
  double env_steps_per_sec = 0;       // timed steps / wall time, updates included
  double ms_per_update = 0;           // mean wall time of one update
  double allocs_per_update = 0;       // malloc-level allocations per update (AllocGuard)
  double allocs_per_step = 0;         // ... per env step, updates included
  double aux_loss = 0;                // mean unscaled auxiliary loss over the timed updates
  double aux_capped = 0;              // LOAD head: mean share of logits on the cap's flat part
  double td_loss = 0, grad_norm = 0;  // means over the timed updates (norm before clipping)
  double from_sil = 0;                // mean samples per update drawn from the SIL buffer
  double bound_lifts = 0;             // mean SIL targets per update the return bound raised
  double target_clamps = 0;           // mean targets per update the TD target bound clamped
  std::uint64_t sil_frames = 0;       // SIL buffer contents when timing starts
  std::uint64_t steps = 0, updates = 0;
  int update_every = 0;  // as run (the preset's default when the config said 0)
};
TrainBench bench_train(const TrainConfig& c, std::uint64_t timed_steps);

}  // namespace agent
