// `loadkit bench explore`: how often the agent's own exploration policy (epsilon = 1)
// completes a task — the rate at which a sparse-reward learner sees its first successes.
//
//   loadkit bench explore --task toast-bread --episodes 2000 --json
//
// The policy is exactly the learner's epsilon draw: uniform over the 8 navigation actions
// plus 8 interactions x each visible object (agent/learner.h num_actions), with visibility
// from the rendered instance buffer (the pixel bounding box, a training run's default) in
// the latest layout. Episodes use the task's time limit and are seeded like training
// episodes (one splitmix64 stream from --seed).
//
//   loadkit bench explore --task slice-bread --episodes 300 --stages --json
//
// --stages adds, per interaction stage of the task's script, how often its target was
// within reach, listed, passed the bounding-box test, how often the stage's interaction
// would have succeeded and how often it was done (agent/explore_stats.h). --visibility
// rendered lists objects by the pixel count, geometric by the projected-bounds test (an
// experiment); --layout 1 measures the first layout. --draw type-first draws an action
// type first, then a listed target (agent::RandomDraw; an experiment: agents draw uniformly).
#include <chrono>
#include <cstdio>
#include <string>

#include "agent/env.h"
#include "agent/explore_stats.h"
#include "agent/learner.h"
#include "cli/commands.h"
#include "engine/collision.h"
#include "engine/json.h"
#include "engine/rng.h"
#include "kitchen/model.h"

namespace cli {
namespace {

struct BenchExploreOptions {
  std::string task = "toast-bread";
  long episodes = 1000;
  std::uint64_t seed = 1;
  bool json = false;
  bool stages = false;
  std::string visibility = "pixel-box";
  int layout = kitchen::kLatestLayout;
  std::string draw = "uniform";
};

void run(const BenchExploreOptions& o) {
  if (o.episodes <= 0) throw Error("--episodes must be positive");
  const kitchen::TaskId t = parse_task_or_throw(o.task);
  kitchen::Visibility vis;
  if (!kitchen::parse_visibility(o.visibility, &vis))
    throw Error("--visibility must be rendered, pixel-box or geometric, got '" + o.visibility +
                "'");
  agent::RandomDraw draw = agent::RandomDraw::kUniform;
  if (o.draw == "type-first")
    draw = agent::RandomDraw::kTypeFirst;
  else if (o.draw != "uniform")
    throw Error("--draw must be uniform or type-first, got '" + o.draw + "'");
  engine::warm_up_collision();
  agent::Env env;
  kitchen::KitchenConfig kc;
  kc.visibility = vis;
  kc.layout = o.layout;
  agent::env_init(env, t, kitchen::kPatchSmall, kc);
  agent::ExploreStats stats;
  agent::explore_stats_init(stats, *env.model, o.stages);
  engine::Rng rng = engine::Rng::from_seed(o.seed, 0x6578706c6f7265ull /* "explore" */);
  std::uint64_t episode_seeds = o.seed;
  long successes = 0, steps = 0, success_steps = 0, interactions = 0, interactions_ok = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long e = 0; e < o.episodes; ++e) {
    agent::env_reset(env, engine::splitmix64(episode_seeds));
    for (;;) {
      const int n = env.obs->num_visible;
      const int a = agent::random_action(draw, n, rng);
      const kitchen::Action act = agent::decode_action(a);
      agent::explore_frame(stats, *env.model, *env.data);
      const int target = agent::explore_target(*env.data, act);
      const kitchen::StepResult r = agent::env_step(env, act);
      agent::explore_action(stats, *env.model, *env.data, act, target, r);
      ++steps;
      if (act.type >= kitchen::kNumNavActions) {
        ++interactions;
        interactions_ok += r.action_ok ? 1 : 0;
      }
      if (r.success) {
        ++successes;
        success_steps += env.data->step_count;
      }
      if (env.data->done) break;
    }
    agent::explore_episode_end(stats, env.data->success != 0);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double rate = static_cast<double>(successes) / static_cast<double>(o.episodes);
  const double mean_len = successes ? static_cast<double>(success_steps) / successes : 0.0;
  const double ok = interactions ? static_cast<double>(interactions_ok) / interactions : 0.0;
  if (o.json) {
    engine::Json j;
    j["bench"] = "explore";
    j["task"] = o.task;
    j["episodes"] = o.episodes;
    j["successes"] = successes;
    j["success_rate"] = engine::decimals(rate, 5);
    j["mean_success_length"] = engine::decimals(mean_len, 1);
    j["steps"] = steps;
    j["interaction_ok_fraction"] = engine::decimals(ok, 4);
    j["steps_per_sec"] = engine::decimals(static_cast<double>(steps) / seconds, 0);
    j["visibility"] = o.visibility;
    j["layout"] = o.layout;
    j["draw"] = o.draw;
    const engine::Json x = agent::explore_stats_json(stats);
    j["mean_visible"] = x["mean_visible"];
    j["mean_actions"] = x["mean_actions"];
    if (o.stages) {
      j["stages"] = x["stages"];
      j["interactions"] = x["interactions"];
    }
    std::printf("%s\n", engine::json_text(j).c_str());
  } else {
    std::printf(
        "task %s: %ld of %ld random episodes successful (%.3f%%), mean successful length %.1f, "
        "%.1f%% of interactions succeed, %.2f visible objects and %.1f actions per frame, "
        "%.0f steps/s\n",
        o.task.c_str(), successes, o.episodes, 100.0 * rate, mean_len, 100.0 * ok,
        static_cast<double>(stats.visible_sum) / static_cast<double>(stats.frames),
        static_cast<double>(stats.actions_sum) / static_cast<double>(stats.frames),
        static_cast<double>(steps) / seconds);
    if (o.stages) std::fputs(agent::explore_stages_text(stats).c_str(), stdout);
  }
}

}  // namespace

void add_bench_explore_command(CLI::App& bench) {
  auto o = std::make_shared<BenchExploreOptions>();
  CLI::App* c = bench.add_subcommand(
      "explore", "Success rate of the agent's epsilon = 1 policy (rendered visibility)");
  c->add_option("--task", o->task, "Task slug")->capture_default_str();
  c->add_option("--episodes", o->episodes, "Episodes")
      ->capture_default_str()
      ->check(integer(1, kMaxCount));
  c->add_option("--seed", o->seed, "Seed")->capture_default_str();
  c->add_flag("--json", o->json, "Print one JSON object");
  c->add_flag("--stages", o->stages,
              "Per script stage: target reachable / listed / box-visible, interaction possible, "
              "done (agent/explore_stats.h)");
  c->add_option("--visibility", o->visibility,
                "pixel-box (the pixel bounding box's area, as the agents train by default), "
                "rendered (the pixel count) or geometric (projected bounds, an experiment)")
      ->capture_default_str();
  add_layout_option(c, &o->layout);
  c->add_option("--draw", o->draw,
                "How a random action is drawn: uniform over all actions (as the agents train) "
                "or type-first (an action type, then a listed target; an experiment)")
      ->capture_default_str();
  c->callback([o] { run(*o); });
}

}  // namespace cli
