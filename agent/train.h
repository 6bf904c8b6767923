// The training loop: epsilon-greedy acting in the kitchen, replay + SIL insertion, one
// gradient step every `update_every` environment steps, evaluation every `eval_every`
// steps, metrics.csv rows and atomic checkpoints; resumable to the bit.
//
//   agent::TrainConfig c;  c.task = "fill-cup";  c.agent = "load";  c.out = "runs/x";
//   agent::TrainResult r = agent::train(c);            // runs to c.steps, writes runs/x/*
//   agent::TrainResult r2 = agent::resume("runs/x");   // continues from checkpoint.bin
//   agent::resume("runs/x", {}, /*steps=*/1000000);    // ... to a longer budget
//   agent::EvalResult e = agent::evaluate_checkpoint("runs/x/checkpoint.bin", 20, seed, 0.1f);
//
// Run directory: config.txt (the options), metrics.csv (one row per evaluation),
// checkpoint.bin (everything needed to continue: weights, Adam, RNGs, kitchen Data,
// replay contents, counters, the open episode of the log; versioned, fingerprinted,
// checksummed, written to .tmp and renamed), summary.txt (the final summary line),
// episodes.bin (every finished training and evaluation episode, kitchen/trace.h).
//   agent::slim_checkpoint("runs/x", "keep/x");  // ~15 MB: the replay is rebuilt from
//   agent::resume("keep/x");                      //   episodes.bin when it resumes
//   agent::install_stop_signals();  // SIGINT/SIGTERM: checkpoint at the current step, return
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "agent/epsilon.h"
#include "nets/models.h"

namespace agent {

struct TrainConfig {
  std::string task = "fill-cup";
  std::string agent = "load";
  std::string preset = "compact";
  std::uint64_t seed = 1;
  std::uint64_t steps = 500000;          // the paper's sample budget
  std::uint64_t eval_every = 25000;      // paper: evaluate every 25K frames ...
  std::uint64_t eval_frames = 5000;      // ... for 5K frames
  float eval_epsilon = 0.1f;             // paper appendix table
  std::uint64_t learn_start = 1000;      // env steps before the first update (paper silent)
  int update_every = 0;                  // env steps per gradient step; 0: the preset's
                                         // default_update_every (docs/agent.md)
  EpsilonSchedule epsilon;               // 1 -> 0.1 (docs/agent.md)
  float lr = 1.8e-5f;                    // Adam learning rate (paper appendix table)
  float target_tau = 0.00067f;           // Polyak target smoothing per gradient step (paper)
  float q_init = 0.0f;                   // added to the Q heads' output biases at init
  float model_temperature = 8.75e-5f;    // LOAD head's tau (paper's hyperparameter table)
  bool sil_return_bound = false;         // SIL targets bounded below by the return
                                         // (agent::LearnerConfig; off: the paper's text)
  std::uint32_t replay_frames = 150000;  // paper: regular replay buffer
  std::uint32_t sil_frames = 50000;      // paper: SIL buffer
  int patch = 32;                        // object patch side (32; 64 for slice/salad)
  std::string out;                       // run directory ("" = no files: tests)
  bool progress = true;                  // progress bar / periodic lines on stderr
  // test hook: called after every env step with the step count (e.g. to SIGKILL)
  std::function<void(std::uint64_t)> on_step;
};

// Env steps per gradient step when TrainConfig::update_every is 0: 8 for `compact` (so a
// 500,000-frame run fits the one-hour budget on one core, docs/agent.md), 4 (Atari
// DQN's ratio) for `paper` and `tiny`.
int default_update_every(const std::string& preset);

struct MetricsRow {
  std::uint64_t step = 0;
  double eval_success = 0, eval_return = 0;
  std::uint64_t eval_episodes = 0, train_episodes = 0, train_successes = 0, updates = 0;
  double epsilon = 0, td_loss = 0, aux_loss = 0, steps_per_sec = 0;
};

struct TrainResult {
  std::uint64_t steps = 0, episodes = 0, successes = 0, updates = 0;
  double max_eval_success = 0, last_eval_success = 0;
  std::uint64_t weights_hash = 0;
  double seconds = 0;
  int stopped_by = 0;  // the signal that stopped the run before its budget, else 0
};

struct EvalResult {
  std::uint64_t episodes = 0, successes = 0, frames = 0;
  double success_rate = 0, mean_return = 0;
};

// Networks of a preset name: "paper" and "compact" (nets), and "tiny" (tests and smoke
// runs only: the same code at a fraction of the cost; never reported as a result).
nets::ModelConfig net_config(const std::string& preset);

class Reader;  // agent/serialize.h

// Reads the header section of a run checkpoint (magic, version, build fingerprint, config)
// and leaves `r` at the learner section; throws FormatError with one line. The probe uses
// it to load a trained encoder, so there is one reader of the format.
TrainConfig read_run_header(Reader& r);

// Throws std::invalid_argument (one line) for unknown task / agent / preset or bad numbers.
void validate(const TrainConfig& c);
// Throws std::invalid_argument when c.out already holds a run (a checkpoint.bin): starting
// afresh there would truncate its metrics.csv and episodes.bin.
TrainResult train(const TrainConfig& c);
// Continues the run in run_dir from its checkpoint to its step budget, or to `steps` when
// given (a longer budget, e.g. train 250K then resume to 500K; epsilon then anneals over
// the new budget, so the run differs from one trained with that budget from the start).
// `progress` as TrainConfig::progress (it is not part of the checkpoint).
TrainResult resume(const std::string& run_dir,
                   const std::function<void(std::uint64_t)>& on_step = {}, std::uint64_t steps = 0,
                   bool progress = true);

// Makes SIGINT and SIGTERM stop train() and resume() cleanly: the loop finishes the env
// step (or evaluation) it is in, writes checkpoint.bin at that step - between metrics
// rows too, so a stopped run loses nothing - and returns with TrainResult::stopped_by set
// and no summary.txt; resume() then continues to the bit, as after a row's checkpoint.
// Each signal's handler is reset when it fires, so a second Ctrl-C ends the process at
// once (the checkpoint on disk stays the previous one: it is renamed into place whole).
// A signal that is ignored when it is called (a shell's background job and SIGINT) stays so.
void install_stop_signals();
// A slim copy of a run: checkpoint.bin without the replay and SIL contents (~15 MB for
// `compact` against ~3 GB), which resume() rebuilds by re-simulating the run's training
// episodes from episodes.bin and checks against a hash kept in the checkpoint. Before
// leaving the contents out, slim_checkpoint rebuilds them once and compares, so a log
// that cannot rebuild them is refused here, not at resume. out_dir receives checkpoint.bin,
// config.txt, and metrics.csv and episodes.bin cut at the checkpoint; out_dir == run_dir
// replaces the checkpoint in place. Throws FormatError (one line).
struct SlimResult {
  std::uint64_t step = 0;      // env steps of the checkpoint
  std::uint64_t episodes = 0;  // log records it counts (training and evaluation)
  std::uint64_t full_bytes = 0, slim_bytes = 0;
  double rebuild_seconds = 0;  // the check's re-simulation
};
SlimResult slim_checkpoint(const std::string& run_dir, const std::string& out_dir);

EvalResult evaluate_checkpoint(const std::string& checkpoint, std::uint64_t episodes,
                               std::uint64_t seed, float epsilon);

// Speed of the training loop as configured (acting + stepping + rendering + replay +
// updates every c.update_every steps), after c.learn_start warm-up steps; no evaluation.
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
  std::uint64_t sil_frames = 0;       // SIL buffer contents when timing starts
  std::uint64_t steps = 0, updates = 0;
  int update_every = 0;  // as run (the preset's default when the config said 0)
};
TrainBench bench_train(const TrainConfig& c, std::uint64_t timed_steps);

std::string metrics_header();
std::string format_row(const MetricsRow& r);

}  // namespace agent
