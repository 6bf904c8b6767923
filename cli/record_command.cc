// `loadkit record`: runs a policy in a task kitchen and writes a trace (kitchen/trace.h).
//
//   loadkit record --task cook-potato --seed 7 --policy random --steps 500 --out cook.trace
//   loadkit replay cook.trace                    # "replayed 500 steps, 0 divergences"
//   loadkit record --policy runs/fill-cup-load-1/checkpoint.bin --seed 3 --out agent.trace
//
// Policies: `random` (kitchen/scenarios.h RandomPolicy seeded with --seed; a finished
// episode restarts with the policy's next episode seed, recorded in the trace); `scripted`
// (the task's scripted solver, kitchen/solver.h, for one episode from reset(--seed);
// --steps caps the recorded steps); any other value is a run checkpoint written by
// `loadkit train`, whose agent acts epsilon-greedily (--epsilon, paper's evaluation 0.1) in
// the kitchen it was trained in (its task, visibility, layout and patch size; agent/
// policy.h). See docs/formats.md "Trace".
#include <cstdio>
#include <memory>
#include <string>

#include "agent/policy.h"
#include "cli/commands.h"
#include "kitchen/model.h"
#include "kitchen/trace.h"
#include "kitchen/trace_file.h"

namespace cli {

namespace {

struct RecordOptions {
  std::string task;
  std::uint64_t seed = 1;
  std::string policy = "random";
  int steps = 500;
  std::string out;
  std::string visibility;  // "" = geometric (a checkpoint fixes its own)
  int patch = 0;           // 0 = kPatchSmall (a checkpoint fixes its own)
  int layout = 0;          // 0 = kitchen::kLatestLayout (a checkpoint fixes its own)
  float epsilon = 0.1f;
};

kitchen::Trace record_kitchen_policy(const RecordOptions& o, kitchen::SolveResult* solved) {
  if (o.task.empty()) throw Error("--task is required for the random and scripted policies");
  const kitchen::TaskId task = parse_task_or_throw(o.task);
  kitchen::KitchenConfig cfg;
  if (!o.visibility.empty() && !kitchen::parse_visibility(o.visibility, &cfg.visibility))
    throw Error("--visibility must be geometric, rendered or pixel-box, got '" + o.visibility +
                "'");
  if (o.layout != 0) cfg.layout = o.layout;
  const int patch = o.patch == 0 ? kitchen::kPatchSmall : o.patch;
  if (patch != kitchen::kPatchSmall && patch != kitchen::kPatchLarge)
    throw Error("--patch must be 32 or 64");
  kitchen::TraceHeader h = kitchen::trace_header(task, cfg, o.seed);
  h.patch_size = patch;
  return o.policy == "scripted" ? kitchen::record_scripted(h, o.steps, solved)
                                : kitchen::record_random(h, o.steps);
}

kitchen::Trace record_checkpoint_policy(const RecordOptions& o) {
  if (!o.visibility.empty() || o.patch != 0 || o.layout != 0)
    throw Error(
        "--visibility, --patch and --layout do not apply to a checkpoint policy (the agent acts "
        "in the kitchen it was trained in)");
  if (!(o.epsilon >= 0.0f && o.epsilon <= 1.0f)) throw Error("--epsilon must be in [0, 1]");
  const std::unique_ptr<agent::CheckpointAgent> p = agent::load_checkpoint_agent(o.policy);
  if (!o.task.empty() && o.task != p->cfg.task)
    throw Error("--task " + o.task + ": the checkpoint's agent was trained on " + p->cfg.task);
  return agent::record_checkpoint(*p, o.seed, o.steps, o.epsilon);
}

void run_record(const RecordOptions& o) {
  if (o.steps < 1 || static_cast<std::uint32_t>(o.steps) > kitchen::kMaxTraceSteps)
    throw Error("--steps must be in 1.." + std::to_string(kitchen::kMaxTraceSteps));
  const bool kitchen_policy = o.policy == "random" || o.policy == "scripted";
  kitchen::SolveResult solved{};
  const kitchen::Trace t =
      kitchen_policy ? record_kitchen_policy(o, &solved) : record_checkpoint_policy(o);
  kitchen::save_trace(t, o.out);
  int resets = 0;
  for (const kitchen::TraceStep& s : t.steps) resets += (s.flags & kitchen::kStepReset) != 0;
  if (o.policy == "scripted")
    std::printf("scripted solver: %s after %d steps%s%s\n", solved.success ? "success" : "failed",
                solved.steps, solved.success ? "" : " at ", solved.failure);
  char by[128] = "";
  if (!kitchen_policy)
    std::snprintf(by, sizeof by, " by %s (epsilon %.3g)", t.header.producer, o.epsilon);
  std::printf("recorded %zu steps (%d episode%s) of %s seed %llu%s to %s\n", t.steps.size(),
              resets + 1, resets == 0 ? "" : "s", kitchen::task_slug(t.header.task),
              static_cast<unsigned long long>(o.seed), by, o.out.c_str());
}

}  // namespace

void add_record_command(CLI::App& app) {
  auto o = std::make_shared<RecordOptions>();
  CLI::App* c = app.add_subcommand("record", "Run a policy and write a replayable trace");
  c->add_option("--task", o->task, "Task slug (a checkpoint policy uses its own)");
  c->add_option("--seed", o->seed, "Reset seed (and the policy's seed)")->capture_default_str();
  c->add_option("--policy", o->policy, "random, scripted, or a run's checkpoint.bin")
      ->capture_default_str();
  c->add_option("--steps", o->steps, "Steps to record")
      ->capture_default_str()
      ->check(integer(1, kitchen::kMaxTraceSteps));
  c->add_option("--out", o->out, "Trace file to write")->required()->check(non_empty());
  c->add_option("--visibility", o->visibility,
                "geometric (default), rendered (pixel count) or pixel-box (pixel bounding box)");
  c->add_option("--layout", o->layout,
                "The kitchen's layout, 1 or 2 (default: the latest, 2; docs/kitchen.md)")
      ->check(integer(kitchen::kFirstLayout, kitchen::kLatestLayout));
  c->add_option("--patch", o->patch, "Object patch size 32 (default) or 64")
      ->check(one_of({32, 64}));
  c->add_option("--epsilon", o->epsilon, "Checkpoint policy: exploration (paper's eval 0.1)")
      ->capture_default_str()
      ->check(real(0, 1));
  c->callback([o] { run_record(*o); });
}

}  // namespace cli
