// `loadkit record`: runs a policy in a task kitchen and writes a trace (kitchen/trace.h).
//
//   loadkit record --task cook-potato --seed 7 --policy random --steps 500 --out cook.trace
//   loadkit replay cook.trace                    # "replayed 500 steps, 0 divergences"
//
// Policies: `random` (kitchen/scenarios.h RandomPolicy seeded with --seed; a finished
// episode restarts with the policy's next episode seed, recorded in the trace); `scripted`
// (the task's scripted solver, kitchen/solver.h, for one episode from reset(--seed);
// --steps caps the recorded steps). See docs/formats.md "Trace".
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "kitchen/model.h"
#include "kitchen/trace.h"

namespace cli {

namespace {

struct RecordOptions {
  std::string task;
  std::uint64_t seed = 1;
  std::string policy = "random";
  int steps = 500;
  std::string out;
  std::string visibility = "geometric";
  int patch = kitchen::kPatchSmall;
};

void run_record(const RecordOptions& o) {
  kitchen::TaskId task;
  if (!kitchen::parse_task(o.task, &task))
    throw Error("unknown task '" + o.task + "' (expected one of: " + kitchen::task_list() + ")");
  if (o.steps < 1 || static_cast<std::uint32_t>(o.steps) > kitchen::kMaxTraceSteps)
    throw Error("--steps must be in 1.." + std::to_string(kitchen::kMaxTraceSteps));
  kitchen::KitchenConfig cfg;
  if (o.visibility == "rendered")
    cfg.visibility = kitchen::Visibility::Rendered;
  else if (o.visibility != "geometric")
    throw Error("--visibility must be geometric or rendered, got '" + o.visibility + "'");
  if (o.patch != kitchen::kPatchSmall && o.patch != kitchen::kPatchLarge)
    throw Error("--patch must be 32 or 64");
  if (o.policy != "random" && o.policy != "scripted")
    throw Error(
        "--policy must be random or scripted (checkpoint policies need the agent's act-from-"
        "checkpoint API, which does not exist yet), got '" +
        o.policy + "'");
  kitchen::TraceHeader h = kitchen::trace_header(task, cfg, o.seed);
  h.patch_size = o.patch;
  kitchen::SolveResult solved{};
  const kitchen::Trace t = o.policy == "scripted" ? kitchen::record_scripted(h, o.steps, &solved)
                                                  : kitchen::record_random(h, o.steps);
  kitchen::save_trace(t, o.out);
  int resets = 0;
  for (const kitchen::TraceStep& s : t.steps) resets += (s.flags & kitchen::kStepReset) != 0;
  if (o.policy == "scripted")
    std::printf("scripted solver: %s after %d steps%s%s\n", solved.success ? "success" : "failed",
                solved.steps, solved.success ? "" : " at ", solved.failure);
  std::printf("recorded %zu steps (%d episode%s) of %s seed %llu to %s\n", t.steps.size(),
              resets + 1, resets == 0 ? "" : "s", kitchen::task_slug(task),
              static_cast<unsigned long long>(o.seed), o.out.c_str());
}

}  // namespace

void add_record_command(CLI::App& app) {
  auto o = std::make_shared<RecordOptions>();
  CLI::App* c = app.add_subcommand("record", "Run a policy and write a replayable trace");
  c->add_option("--task", o->task, "Task slug")->required();
  c->add_option("--seed", o->seed, "Reset seed (and the random policy's seed)")
      ->capture_default_str();
  c->add_option("--policy", o->policy, "random or scripted")->capture_default_str();
  c->add_option("--steps", o->steps, "Steps to record")->capture_default_str();
  c->add_option("--out", o->out, "Trace file to write")->required();
  c->add_option("--visibility", o->visibility, "geometric or rendered")->capture_default_str();
  c->add_option("--patch", o->patch, "Object patch size 32 or 64")->capture_default_str();
  c->callback([o] { run_record(*o); });
}

}  // namespace cli
