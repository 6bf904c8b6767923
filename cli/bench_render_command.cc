// `loadkit bench render`: full observations per second (300x300 render + ego + patches).
//
//   loadkit bench render --json                       # cook-potato, 20000 observations
//   loadkit bench render --json --task make-salad --obs 50000 --patch 64
//
// The views cycle over every spawn cell x 4 yaws x 5 pitches of the task's kitchen (the
// agent's real camera poses), observe() in Visibility::Rendered mode on one core.
// Allocations are counted at the malloc level (arena::AllocGuard) over the timed calls,
// after one warm-up pass over all views.
#include <chrono>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>

#include "arena/alloc_counter.h"
#include "cli/commands.h"
#include "engine/json.h"
#include "kitchen/observation.h"
#include "kitchen/step.h"

namespace cli {
namespace {

// CPU time of this thread: on a shared machine it is closer to the speed on an idle core
// than the wall clock (both are reported).
double thread_cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Options {
  std::string task = "cook-potato";
  long obs = 20000;
  int patch = 32;
  std::uint64_t seed = 1;
  bool json = false;
};

void run(const Options& o) {
  const kitchen::TaskId task = parse_task_or_throw(o.task);
  if (o.obs <= 0) throw Error("--obs must be positive");
  if (o.patch != 32 && o.patch != 64) throw Error("--patch must be 32 or 64");
  kitchen::KitchenConfig cfg;
  cfg.visibility = kitchen::Visibility::Rendered;
  auto m = std::make_unique<kitchen::Model>(kitchen::build_model(task, cfg));
  auto d = std::make_unique<kitchen::Data>();
  kitchen::reset(*m, *d, o.seed);
  auto r = std::make_unique<kitchen::Renderer>();
  kitchen::renderer_init(*r, *m);
  auto obs = std::make_unique<kitchen::Observation>();
  kitchen::ObserveOptions opt;
  opt.patch_size = o.patch;
  const int views = kitchen::kNumSpawns * 4 * kitchen::kNumPitches;
  auto set_view = [&](long i) {
    const int v = static_cast<int>(i % views);
    const int cell = m->spawn_cells[v / (4 * kitchen::kNumPitches)];
    d->agent_ix = static_cast<std::int8_t>(cell / kitchen::kGridCells);
    d->agent_iz = static_cast<std::int8_t>(cell % kitchen::kGridCells);
    d->agent_yaw = static_cast<std::uint8_t>((v / kitchen::kNumPitches) % 4);
    d->agent_pitch = static_cast<std::uint8_t>(v % kitchen::kNumPitches);
  };
  for (long i = 0; i < views; ++i) set_view(i), kitchen::observe(*m, *d, *r, *obs, opt);
  // timed run, with per-stage times from a second (profiled) pass so that clock reads do
  // not weigh on the headline figure
  long visible = 0;
  std::uint64_t allocs = 0;
  double seconds = 0, cpu = 0;
  {
    arena::AllocGuard guard;
    const double c0 = thread_cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    for (long i = 0; i < o.obs; ++i) {
      set_view(i);
      kitchen::observe(*m, *d, *r, *obs, opt);
      visible += obs->num_visible;
    }
    const auto t1 = std::chrono::steady_clock::now();
    cpu = thread_cpu_seconds() - c0;
    seconds = std::chrono::duration<double>(t1 - t0).count();
    allocs = guard.allocations();
  }
  kitchen::ObserveProfile prof;
  opt.profile = &prof;
  const long profiled = o.obs < 5000 ? o.obs : 5000;
  for (long i = 0; i < profiled; ++i) set_view(i), kitchen::observe(*m, *d, *r, *obs, opt);
  const double n = static_cast<double>(prof.calls);
  const double obs_per_sec = static_cast<double>(o.obs) / seconds;
  const double obs_per_cpu_sec = static_cast<double>(o.obs) / cpu;
  if (o.json) {
    engine::Json j;
    j["bench"] = "render";
    j["task"] = o.task;
    j["observations"] = o.obs;
    j["image"] = kitchen::kImageSize;
    j["patch"] = o.patch;
    j["obs_per_sec"] = engine::decimals(obs_per_sec, 1);
    j["obs_per_cpu_sec"] = engine::decimals(obs_per_cpu_sec, 1);
    j["ms_per_obs"] = engine::decimals(1e3 / obs_per_sec, 4);
    engine::Json& stage = j["stage_ms"];
    stage["raster"] = engine::decimals(1e3 * prof.raster / n, 4);
    stage["resolve"] = engine::decimals(1e3 * prof.resolve / n, 4);
    stage["ego"] = engine::decimals(1e3 * prof.ego / n, 4);
    stage["visible"] = engine::decimals(1e3 * prof.visible / n, 4);
    stage["patches"] = engine::decimals(1e3 * prof.patches / n, 4);
    j["mean_visible"] =
        engine::decimals(static_cast<double>(visible) / static_cast<double>(o.obs), 2);
    j["mesh_triangles"] = r->meshes.total_triangles;
    j["allocs_per_obs"] =
        engine::decimals(static_cast<double>(allocs) / static_cast<double>(o.obs), 4);
    std::printf("%s\n", engine::json_text(j).c_str());
  } else {
    std::printf(
        "render %s: %.0f obs/s wall, %.0f obs/s cpu (%.3f ms/obs), %.2f visible/obs, "
        "%.4f allocs/obs\n",
        o.task.c_str(), obs_per_sec, obs_per_cpu_sec, 1e3 / obs_per_sec,
        static_cast<double>(visible) / static_cast<double>(o.obs),
        static_cast<double>(allocs) / static_cast<double>(o.obs));
    std::printf("  stages (ms): raster %.4f resolve %.4f ego %.4f visible %.4f patches %.4f\n",
                1e3 * prof.raster / n, 1e3 * prof.resolve / n, 1e3 * prof.ego / n,
                1e3 * prof.visible / n, 1e3 * prof.patches / n);
  }
}

}  // namespace

void add_bench_render_command(CLI::App& bench) {
  auto o = std::make_shared<Options>();
  auto* cmd = bench.add_subcommand("render", "Observations per second: render + ego + patches");
  cmd->add_option("--task", o->task, "Task slug (its kitchen and objects)");
  cmd->add_option("--obs", o->obs, "Timed observations")->check(integer(1, kMaxCount));
  cmd->add_option("--patch", o->patch, "Patch size, 32 or 64")->check(one_of({32, 64}));
  cmd->add_option("--seed", o->seed, "Reset seed");
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->callback([o] { run(*o); });
}

}  // namespace cli
