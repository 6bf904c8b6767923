// The `loadkit` subcommands. Each *_command.cc defines one add_*_command that registers
// its CLI11 subcommand and a callback; main.cc calls them in the order --help lists them.
//
// Errors: a callback throws cli::Error (or any std::exception) with a one-line message;
// main prints "loadkit: error: <message>" and exits with status 1. Usage errors exit 2;
// cli::Exit sets another status.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "cli/number_flags.h"
#include "kitchen/model.h"

namespace agent {
struct TrainConfig;
}

namespace cli {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Ends the command with `status` after main prints "loadkit: <message>" (not an error: e.g.
// a training run stopped by a signal exits 128 + the signal, as a shell reports it).
class Exit : public std::runtime_error {
 public:
  Exit(int status, const std::string& message) : std::runtime_error(message), status(status) {}
  int status;
};

// Largest step, frame or episode count a flag accepts (cli::integer): 2,000 times the
// paper's 500K-step budget. A larger value is a typo, not a run, and it keeps every counter
// derived from it far from wrapping.
inline constexpr std::uint64_t kMaxCount = 1000000000;
// Largest --replay / --sil buffer: ten times the paper's 150K + 50K frames (~17 KB a frame
// of a pixel agent, docs/agent.md: ~34 GB, past any machine that would run it).
inline constexpr std::uint64_t kMaxBufferFrames = 2000000;

// The task named by a --task value; throws Error "unknown task 'X' (expected one of: ...)"
// otherwise. Commands that also take "all" test for it first and pass allow_all so the
// message lists it.
kitchen::TaskId parse_task_or_throw(const std::string& name, bool allow_all = false);
// Registers --layout (the kitchen's homes, kitchen::kFirstLayout .. kLatestLayout) on `cmd`.
void add_layout_option(CLI::App* cmd, int* layout);

// Registers the options that describe a training run (task, agent, seed, preset, update
// ratio, epsilon schedule, learning rate, target smoothing, buffers, patch) on `cmd`, writing into
// `c`; `loadkit train` and `loadkit bench train` share them so the two commands cannot drift apart.
void add_train_config_options(CLI::App* cmd, agent::TrainConfig& c);
// In the callback, after parsing: applies --protocol (default `paper`) to `c`, keeping
// every protocol setting the command line gave explicitly, whatever the flags' order;
// throws Error (one line listing the protocols) for an unknown name.
void apply_train_protocol(CLI::App* cmd, agent::TrainConfig& c);
// The budget of a `loadkit train` run: --steps, --eval-every, --eval-frames, --learn-start
// (`loadkit train` and `loadkit sweep plan`).
void add_train_budget_options(CLI::App* cmd, agent::TrainConfig& c);

void add_version_command(CLI::App& app);
void add_solve_command(CLI::App& app);            // `loadkit solve`
void add_render_command(CLI::App& app);           // `loadkit render`
void add_record_command(CLI::App& app);           // `loadkit record` (trace a policy run)
void add_replay_command(CLI::App& app);           // `loadkit replay` (traces, run episodes)
void add_diff_command(CLI::App& app);             // `loadkit diff` (first divergent step)
void add_train_command(CLI::App& app);            // `loadkit train` (agent/train.h)
void add_eval_command(CLI::App& app);             // `loadkit eval`
void add_slim_command(CLI::App& app);             // `loadkit slim` (a small resumable copy)
void add_explain_command(CLI::App& app);          // `loadkit explain` (Q values per step)
void add_view_command(CLI::App& app);             // `loadkit view` (an episode as HTML)
void add_report_command(CLI::App& app);           // `loadkit report`
void add_dataset_command(CLI::App& app);          // `loadkit dataset` (agent/dataset.h)
void add_probe_command(CLI::App& app);            // `loadkit probe` (agent/probe.h)
void add_sweep_command(CLI::App& app);            // `loadkit sweep` (agent/sweep_*.h)
void add_sweep_plan_command(CLI::App& sweep);     // `loadkit sweep plan`
void add_sweep_run_command(CLI::App& sweep);      // `loadkit sweep run`
void add_sweep_status_command(CLI::App& sweep);   // `loadkit sweep status`
void add_sweep_slurm_command(CLI::App& sweep);    // `loadkit sweep slurm`, `loadkit sweep cell`
void add_bench_env_command(CLI::App& bench);      // `loadkit bench env`
void add_bench_nets_command(CLI::App& bench);     // `loadkit bench nets`
void add_bench_train_command(CLI::App& bench);    // `loadkit bench train`
void add_bench_render_command(CLI::App& bench);   // `loadkit bench render`
void add_bench_explore_command(CLI::App& bench);  // `loadkit bench explore`
void add_bench_reach_command(CLI::App& bench);    // `loadkit bench reach`

}  // namespace cli
