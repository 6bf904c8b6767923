// `loadkit bench env`: kitchen step() throughput and heap allocations, no rendering.
//
//   loadkit bench env --json                          # all tasks, 200000 steps each
//   loadkit bench env --json --task cook-potato --steps 1000000
//
// Random policy over all 16 action types (kitchen/scenarios.h), episodes reset on done
// (reset time included). Allocations are counted at the malloc level (arena::AllocGuard)
// over the timed steps, after a warm-up of 10000 steps.
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "arena/alloc_counter.h"
#include "cli/commands.h"
#include "engine/collision.h"
#include "engine/json.h"
#include "kitchen/model.h"
#include "kitchen/scenarios.h"
#include "kitchen/step.h"

namespace cli {

namespace {

struct BenchEnvOptions {
  std::string task = "all";
  long steps = 200000;
  std::uint64_t seed = 1;
  bool json = false;
};

struct Measured {
  double seconds;
  std::uint64_t allocs;
  kitchen::RandomStepStats stats;
};

Measured measure(kitchen::TaskId t, long steps, std::uint64_t seed) {
  engine::warm_up_collision();
  const kitchen::Model m = kitchen::build_model(t, kitchen::KitchenConfig{});
  static kitchen::Data d;
  kitchen::RandomPolicy pol = kitchen::RandomPolicy::from_seed(seed);
  kitchen::reset(m, d, pol.next_episode_seed());
  for (int k = 0; k < 10000; ++k) kitchen::random_step(m, d, pol);  // warm-up
  Measured r{};
  arena::AllocGuard guard;
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < steps; ++k) kitchen::random_step(m, d, pol, &r.stats);
  const auto t1 = std::chrono::steady_clock::now();
  r.allocs = guard.allocations();
  r.seconds = std::chrono::duration<double>(t1 - t0).count();
  return r;
}

void run(const BenchEnvOptions& o) {
  if (o.steps <= 0) throw Error("--steps must be positive");
  std::vector<kitchen::TaskId> tasks;
  if (o.task == "all") {
    for (int t = 0; t < kitchen::kNumTasks; ++t) tasks.push_back(static_cast<kitchen::TaskId>(t));
  } else {
    tasks.push_back(parse_task_or_throw(o.task, true));
  }
  double seconds = 0;
  std::uint64_t allocs = 0, steps = 0, episodes = 0, successes = 0;
  engine::Json per_task = engine::Json::object();
  for (kitchen::TaskId t : tasks) {
    const Measured r = measure(t, o.steps, o.seed);
    seconds += r.seconds;
    allocs += r.allocs;
    steps += r.stats.steps;
    episodes += r.stats.episodes;
    successes += r.stats.successes;
    per_task[kitchen::task_slug(t)] =
        engine::decimals(static_cast<double>(r.stats.steps) / r.seconds, 0);
  }
  const double sps = static_cast<double>(steps) / seconds;
  const double aps = static_cast<double>(allocs) / static_cast<double>(steps);
  if (o.json) {
    engine::Json j;
    j["bench"] = "env";
    j["task"] = o.task;
    j["steps"] = steps;
    j["steps_per_sec"] = engine::decimals(sps, 0);
    j["allocs_per_step"] = engine::decimals(aps, 6);
    j["episodes"] = episodes;
    j["successes"] = successes;
    j["steps_per_sec_by_task"] = per_task;
    std::printf("%s\n", engine::json_text(j).c_str());
  } else {
    std::printf(
        "task %s: %llu steps, %.0f steps/s, %.6f allocs/step, %llu episodes, %llu successes\n",
        o.task.c_str(), static_cast<unsigned long long>(steps), sps, aps,
        static_cast<unsigned long long>(episodes), static_cast<unsigned long long>(successes));
  }
}

}  // namespace

void add_bench_env_command(CLI::App& bench) {
  auto o = std::make_shared<BenchEnvOptions>();
  CLI::App* c =
      bench.add_subcommand("env", "Kitchen step() throughput and allocations (no rendering)");
  c->add_option("--task", o->task, "Task slug or 'all'")->capture_default_str();
  c->add_option("--steps", o->steps, "Timed steps per task")
      ->capture_default_str()
      ->check(integer(1, kMaxCount));
  c->add_option("--seed", o->seed, "Policy seed")->capture_default_str();
  c->add_flag("--json", o->json, "Print one JSON object");
  c->callback([o] { run(*o); });
}

}  // namespace cli
