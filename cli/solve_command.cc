// `loadkit solve`: runs the scripted solvers (kitchen/solver.h) over tasks and spawns.
//
//   loadkit solve --task all --spawns all      # one line per task, then "solved N/M"
//   loadkit solve --task cook-potato --spawns 40
//   loadkit solve --list-tasks                 # the task table's slugs, one per line
//
// Exit status 0 only when every requested episode is solved.
#include <cstdio>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "kitchen/model.h"
#include "kitchen/solver.h"
#include "kitchen/step.h"

namespace cli {

namespace {

struct SolveOptions {
  std::string task = "all";
  std::string spawns = "all";
  std::uint64_t seed = 1;
  bool verbose = false;
  bool list_tasks = false;
};

void run_solve(const SolveOptions& o) {
  if (o.list_tasks) {
    for (int t = 0; t < kitchen::kNumTasks; ++t)
      std::printf("%s\n", kitchen::task_slug(static_cast<kitchen::TaskId>(t)));
    return;
  }
  std::vector<kitchen::TaskId> tasks;
  if (o.task == "all") {
    for (int t = 0; t < kitchen::kNumTasks; ++t) tasks.push_back(static_cast<kitchen::TaskId>(t));
  } else {
    tasks.push_back(parse_task_or_throw(o.task, true));
  }
  int first = 0, last = kitchen::kNumSpawns - 1;
  if (o.spawns != "all") {
    std::size_t used = 0;
    int s = -1;
    try {
      s = std::stoi(o.spawns, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != o.spawns.size() || s < 0 || s >= kitchen::kNumSpawns)
      throw Error("--spawns must be 'all' or an index 0..80, got '" + o.spawns + "'");
    first = last = s;
  }
  int solved = 0, total = 0;
  for (kitchen::TaskId t : tasks) {
    const kitchen::Model m = kitchen::build_model(t, kitchen::KitchenConfig{});
    kitchen::Data d;
    int ok = 0, n = 0, max_steps = 0;
    long sum_steps = 0;
    for (int s = first; s <= last; ++s) {
      kitchen::reset_at_spawn(m, d, o.seed, s);
      const kitchen::SolveResult r = kitchen::solve(m, d);
      ++n;
      if (r.success) {
        ++ok;
        sum_steps += r.steps;
        if (r.steps > max_steps) max_steps = r.steps;
      } else if (o.verbose) {
        std::printf("  %s spawn %d: failed at '%s' after %d steps\n", kitchen::task_slug(t), s,
                    r.failure, r.steps);
      }
    }
    std::printf("%-28s solved %d/%d  mean steps %.1f  max steps %d\n", kitchen::task_slug(t), ok, n,
                ok > 0 ? static_cast<double>(sum_steps) / ok : 0.0, max_steps);
    solved += ok;
    total += n;
  }
  std::printf("solved %d/%d\n", solved, total);
  std::fflush(stdout);
  if (solved != total) throw Error(std::to_string(total - solved) + " episode(s) not solved");
}

}  // namespace

void add_solve_command(CLI::App& app) {
  auto o = std::make_shared<SolveOptions>();
  CLI::App* c =
      app.add_subcommand("solve", "Run the scripted solvers: proof every task is solvable");
  c->add_option("--task", o->task, "Task slug or 'all'")->capture_default_str();
  c->add_option("--spawns", o->spawns, "Spawn index 0..80 or 'all'")->capture_default_str();
  c->add_option("--seed", o->seed, "Episode seed")->capture_default_str();
  c->add_flag("--verbose", o->verbose, "Print each failed episode");
  c->add_flag("--list-tasks", o->list_tasks, "Print every task's slug, one per line, and exit");
  c->callback([o] { run_solve(*o); });
}

}  // namespace cli
