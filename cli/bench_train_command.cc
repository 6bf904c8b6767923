// `loadkit bench train`: speed and allocations of the training loop as `loadkit train`
// runs it (acting, kitchen step, rendering, replay, an update every --update-every steps).
//
//   loadkit bench train --json --agent load --preset compact [--steps 400 --task fill-cup]
//
// Prints env_steps_per_sec (updates included), ms_per_update, allocs_per_update,
// allocs_per_step and peak_rss_mb (the process's high-water resident set, buffers sized
// as in a real run unless --replay/--sil shrink them). sil_frames, from_sil_per_update and
// bound_lifts_per_update say whether the SIL buffer (and --sil-bound) took part: the warm-up
// is --learn-start steps of the run's epsilon schedule, annealed over the bench's own
// learn-start + steps + 1, so its epsilon stays near 1 and a short one may see no success.
#include <sys/resource.h>

#include <cstdio>
#include <memory>
#include <string>

#include "agent/train.h"
#include "cli/commands.h"

namespace cli {

void add_bench_train_command(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("train", "Time the training loop (env steps + updates)");
  struct Opts {
    agent::TrainConfig c;
    std::uint64_t steps = 400;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  o->c.learn_start = 200;
  cmd->add_flag("--json", o->json, "Print one JSON object");
  add_train_config_options(cmd, o->c);
  cmd->add_option("--steps", o->steps, "Timed environment steps");
  cmd->add_option("--learn-start", o->c.learn_start, "Warm-up steps before timing");
  cmd->callback([o, cmd] {
    if (o->steps < 1 || o->steps > 10000000) throw Error("--steps must be in 1..10000000");
    apply_train_protocol(cmd, o->c);
    try {
      agent::validate(o->c);
    } catch (const std::invalid_argument& e) {
      throw Error(e.what());
    }
    const agent::TrainBench b = agent::bench_train(o->c, o->steps);
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    const double rss_mb = ru.ru_maxrss / 1024.0;  // Linux: kilobytes
    if (o->json) {
      std::printf(
          "{\"bench\": \"train\", \"agent\": \"%s\", \"preset\": \"%s\", \"task\": \"%s\", "
          "\"threads\": %d, \"update_every\": %d, \"steps\": %llu, \"updates\": %llu, "
          "\"env_steps_per_sec\": %.2f, "
          "\"ms_per_update\": %.3f, \"allocs_per_update\": %.3f, \"allocs_per_step\": %.3f, "
          "\"peak_rss_mb\": %.1f, \"aux_loss\": %.4f, \"aux_capped_fraction\": %.4f, \"td_loss\": "
          "%.5f, \"grad_norm\": %.4f, \"sil_frames\": %llu, \"from_sil_per_update\": %.3f, "
          "\"bound_lifts_per_update\": %.3f}\n",
          o->c.agent.c_str(), o->c.preset.c_str(), o->c.task.c_str(), o->c.threads, b.update_every,
          static_cast<unsigned long long>(b.steps), static_cast<unsigned long long>(b.updates),
          b.env_steps_per_sec, b.ms_per_update, b.allocs_per_update, b.allocs_per_step, rss_mb,
          b.aux_loss, b.aux_capped, b.td_loss, b.grad_norm,
          static_cast<unsigned long long>(b.sil_frames), b.from_sil, b.bound_lifts);
    } else {
      std::printf(
          "%s/%s on %s, %d threads: %.1f env steps/s with an update every %d steps, %.2f "
          "ms/update, "
          "%.2f allocs/update, %.2f allocs/step, peak RSS %.0f MB\n",
          o->c.agent.c_str(), o->c.preset.c_str(), o->c.task.c_str(), o->c.threads,
          b.env_steps_per_sec, b.update_every, b.ms_per_update, b.allocs_per_update,
          b.allocs_per_step, rss_mb);
    }
  });
}

}  // namespace cli
