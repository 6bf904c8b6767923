// `loadkit bench train`: speed and allocations of the training loop as `loadkit train`
// runs it (acting, kitchen step, rendering, experience memory, an update every --update-every
// steps).
//
//   loadkit bench train --json --agent load --preset compact [--steps 400 --task fill-cup]
//
// Prints env_steps_per_sec (updates included), ms_per_update, allocs_per_update,
// allocs_per_step and peak_rss_mb (the process's high-water resident set, buffers sized
// as in a real run unless --replay/--sil shrink them). sil_frames, from_sil_per_update and
// bound_lifts_per_update say whether the SIL buffer (and --sil-bound) took part, and
// target_clamps_per_update how many targets --td-bound clamped: the warm-up
// is --learn-start steps of the run's epsilon schedule, annealed over the bench's own
// learn-start + steps + 1, so its epsilon stays near 1 and a short one may see no success.
#include <sys/resource.h>

#include <cstdio>
#include <memory>
#include <string>

#include "agent/train.h"
#include "cli/commands.h"
#include "engine/json.h"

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
  cmd->add_option("--steps", o->steps, "Timed environment steps")->check(integer(1, 10000000));
  cmd->add_option("--learn-start", o->c.learn_start, "Warm-up steps before timing")
      ->check(integer(0, kMaxCount));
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
      engine::Json j;
      j["bench"] = "train";
      j["agent"] = o->c.agent;
      j["preset"] = o->c.preset;
      j["task"] = o->c.task;
      j["threads"] = o->c.threads;
      j["update_every"] = b.update_every;
      j["steps"] = b.steps;
      j["updates"] = b.updates;
      j["env_steps_per_sec"] = engine::decimals(b.env_steps_per_sec, 2);
      j["ms_per_update"] = engine::decimals(b.ms_per_update, 3);
      j["allocs_per_update"] = engine::decimals(b.allocs_per_update, 3);
      j["allocs_per_step"] = engine::decimals(b.allocs_per_step, 3);
      j["peak_rss_mb"] = engine::decimals(rss_mb, 1);
      j["aux_loss"] = engine::decimals(b.aux_loss, 4);
      j["aux_capped_fraction"] = engine::decimals(b.aux_capped, 4);
      j["td_loss"] = engine::decimals(b.td_loss, 5);
      j["grad_norm"] = engine::decimals(b.grad_norm, 4);
      j["sil_frames"] = b.sil_frames;
      j["from_sil_per_update"] = engine::decimals(b.from_sil, 3);
      j["bound_lifts_per_update"] = engine::decimals(b.bound_lifts, 3);
      j["target_clamps_per_update"] = engine::decimals(b.target_clamps, 3);
      std::printf("%s\n", engine::json_text(j).c_str());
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
