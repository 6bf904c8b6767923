// `loadkit bench explore`: how often the agent's own exploration policy (epsilon = 1)
// completes a task — the rate at which a sparse-reward learner sees its first successes.
//
//   loadkit bench explore --task toast-bread --episodes 2000 --json
//
// The policy is exactly the learner's epsilon draw: uniform over the 8 navigation actions
// plus 8 interactions x each visible object (agent/learner.h num_actions), with visibility
// from the rendered instance buffer as in training. Episodes use the task's time limit and
// are seeded like training episodes (one splitmix64 stream from --seed).
#include <chrono>
#include <cstdio>
#include <string>

#include "agent/env.h"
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
};

void run(const BenchExploreOptions& o) {
  if (o.episodes <= 0) throw Error("--episodes must be positive");
  const kitchen::TaskId t = parse_task_or_throw(o.task);
  engine::warm_up_collision();
  agent::Env env;
  agent::env_init(env, t, kitchen::kPatchSmall);
  engine::Rng rng = engine::Rng::from_seed(o.seed, 0x6578706c6f7265ull /* "explore" */);
  std::uint64_t episode_seeds = o.seed;
  long successes = 0, steps = 0, success_steps = 0, interactions = 0, interactions_ok = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long e = 0; e < o.episodes; ++e) {
    agent::env_reset(env, engine::splitmix64(episode_seeds));
    for (;;) {
      const int n = env.obs->num_visible;
      const int a = static_cast<int>(rng.below(static_cast<std::uint32_t>(agent::num_actions(n))));
      const kitchen::Action act = agent::decode_action(a);
      const kitchen::StepResult r = agent::env_step(env, act);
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
    std::printf("%s\n", engine::json_text(j).c_str());
  } else {
    std::printf(
        "task %s: %ld of %ld random episodes successful (%.3f%%), mean successful length %.1f, "
        "%.1f%% of interactions succeed, %.0f steps/s\n",
        o.task.c_str(), successes, o.episodes, 100.0 * rate, mean_len, 100.0 * ok,
        static_cast<double>(steps) / seconds);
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
  c->callback([o] { run(*o); });
}

}  // namespace cli
