// `loadkit bench reach`: can the agent see what it can reach? For every interaction stage
// of a task's script, over every agent pose (walkable cell x 4 yaws x 5 pitches, the world
// as reset), how often a target is within the 1.5 m reach, on screen, and listed by each
// visibility test, and how many navigation steps the 81 spawns are from the nearest pose
// where it is reachable and listed (agent/reach_survey.h).
//
//   loadkit bench reach --task slice-bread --json
//   loadkit bench reach --task all
#include <cstdio>
#include <string>

#include "agent/reach_survey.h"
#include "cli/commands.h"
#include "engine/json.h"
#include "kitchen/model.h"
#include "kitchen/tasks.h"

namespace cli {
namespace {

struct BenchReachOptions {
  std::string task = "all";
  bool json = false;
  int layout = kitchen::kLatestLayout;
};

void run_one(kitchen::TaskId t, bool json, int layout) {
  kitchen::KitchenConfig cfg;
  cfg.layout = layout;
  const kitchen::Model m = kitchen::build_model(t, cfg);
  const agent::ReachSurvey s = agent::reach_survey(m);
  engine::Json j;
  j["bench"] = "reach";
  j["task"] = kitchen::task_slug(t);
  j["layout"] = layout;
  const engine::Json x = agent::reach_survey_json(s);
  j["poses"] = x["poses"];
  j["stages"] = x["stages"];
  if (json) {
    std::printf("%s\n", engine::json_text(j).c_str());
    return;
  }
  std::printf("task %s: %ld poses\n", kitchen::task_slug(t), s.poses);
  for (const engine::Json& g : j["stages"])
    std::printf(
        "  %-26s reachable %4ld poses (%3d cells): on screen %4ld, > 50 px %4ld, pixel box > 50 "
        "%4ld, bounds > 50 %4ld, max %5u px; from the spawns %5.1f nav steps (max %d)\n",
        g["stage"].get<std::string>().c_str(), g["poses_reachable"].get<long>(),
        g["cells_reachable"].get<int>(), g["poses_on_screen"].get<long>(),
        g["poses_pixels"].get<long>(), g["poses_pixel_bbox"].get<long>(),
        g["poses_bounds"].get<long>(), g["max_pixels"].get<unsigned>(),
        g["mean_nav_steps"].get<double>(), g["max_nav_steps"].get<int>());
}

void run(const BenchReachOptions& o) {
  if (o.task == "all") {
    for (int t = 0; t < kitchen::kNumTasks; ++t)
      run_one(static_cast<kitchen::TaskId>(t), o.json, o.layout);
    return;
  }
  run_one(parse_task_or_throw(o.task), o.json, o.layout);
}

}  // namespace

void add_bench_reach_command(CLI::App& bench) {
  auto o = std::make_shared<BenchReachOptions>();
  CLI::App* c = bench.add_subcommand(
      "reach", "Per task stage: poses where the target is reachable, on screen, listed");
  c->add_option("--task", o->task, "Task slug or all")->capture_default_str();
  c->add_flag("--json", o->json, "Print one JSON object per task");
  add_layout_option(c, &o->layout);
  c->callback([o] { run(*o); });
}

}  // namespace cli
