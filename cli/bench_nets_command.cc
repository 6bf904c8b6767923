// `loadkit bench nets`: forward + backward + Adam of the full Attentive Object-DQN.
//
//   loadkit bench nets --json --preset paper --updates 5
//
// Prints ms_per_update, gflops, allocs_per_update (and the conv layers' share and their
// rate against this core's Eigen SGEMM rate). See nets/benchmark.h for what is timed.
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "nets/benchmark.h"

namespace cli {

namespace {

nets::Variant parse_variant(const std::string& v) {
  if (v == "aodqn" || v == "load") return nets::Variant::kAttention;
  if (v == "dqn") return nets::Variant::kNoAttention;
  if (v == "dqn-avg") return nets::Variant::kMeanPool;
  throw Error("unknown variant '" + v + "' (expected aodqn|load|dqn|dqn-avg)");
}

}  // namespace

void add_bench_nets_command(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("nets", "Time a full network update (forward+backward+Adam)");
  struct Opts {
    bool json = false;
    std::string preset = "paper";
    std::string variant = "aodqn";
    int batch = 50, objects = 20, present = -1, updates = 5;
    bool no_sgemm = false;
    int threads = nets::default_threads();
  };
  auto o = std::make_shared<Opts>();
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->add_option("--preset", o->preset, "Network preset: paper|compact");
  cmd->add_option("--variant", o->variant, "aodqn|load|dqn|dqn-avg");
  cmd->add_option("--batch", o->batch, "Batch size (paper: 50)")->check(integer(1, 4096));
  cmd->add_option("--objects", o->objects, "Objects per state (paper: up to 20)")
      ->check(integer(1, 256));
  cmd->add_option("--present", o->present, "Objects present per state (default: all)")
      ->check(integer(0, 256));
  cmd->add_option("--updates", o->updates, "Timed updates after one warm-up")
      ->check(integer(1, 100000));
  cmd->add_flag("--no-sgemm", o->no_sgemm, "Skip the SGEMM reference measurement");
  cmd->add_option("--threads", o->threads, "Threads (default: the cores this process may use)")
      ->check(CLI::Range(1, nets::kMaxThreads));
  cmd->callback([o] {
    if (o->preset != "paper" && o->preset != "compact")
      throw Error("unknown preset '" + o->preset + "' (expected paper|compact)");
    if (o->batch < 1 || o->batch > 4096) throw Error("--batch must be in 1..4096");
    if (o->objects < 1 || o->objects > 256) throw Error("--objects must be in 1..256");
    if (o->present < -1 || o->present > o->objects)
      throw Error("--present must be in 0..--objects");
    if (o->updates < 1 || o->updates > 100000) throw Error("--updates must be in 1..100000");
    nets::BenchOptions b;
    b.preset = o->preset;
    b.variant = parse_variant(o->variant);
    b.batch = o->batch;
    b.objects = o->objects;
    b.present = o->present;
    b.updates = o->updates;
    b.measure_sgemm = !o->no_sgemm;
    b.threads = o->threads;
    const nets::BenchResult r = nets::run_update_bench(b);
    if (o->json) {
      std::printf("%s\n", nets::to_json(r).c_str());
    } else {
      std::printf("preset %s, batch %d x %d objects, %llu parameters, %d threads\n",
                  r.preset.c_str(), r.batch, r.objects, static_cast<unsigned long long>(r.params),
                  r.threads);
      std::printf("ms_per_update %.3f (forward %.3f), %.2f GFLOP/s, allocs_per_update %.1f\n",
                  r.ms_per_update, r.ms_forward, r.gflops, r.allocs_per_update);
      std::printf("conv layers %.3f ms (%.0f%% of update), %.2f GFLOP/s = %.0f%% of SGEMM %.2f\n",
                  r.conv_ms_per_update, 100 * r.conv_share_of_update, r.conv_gflops,
                  100 * r.conv_fraction_of_sgemm, r.sgemm_gflops);
    }
  });
}

}  // namespace cli
