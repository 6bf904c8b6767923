// Scripted solvers: proof that every task is solvable with the 16 agent actions.
//
//   kitchen::Model m = kitchen::build_model(kitchen::TaskId::CookPotato, {});
//   kitchen::Data d;
//   kitchen::reset_at_spawn(m, d, /*seed=*/1, /*spawn=*/40);
//   kitchen::SolveResult r = kitchen::solve(m, d);      // steps d with step() until done
//   if (r.success) ... r.steps ...
//
//   kitchen::SolveHook hook{on_step, &ctx};            // see every step as it is taken
//   kitchen::solve(m, d, &hook);                        // on_step(ctx, d, action, result)
//
// Each task's script is the paper's key semantic actions ("Go to Knife, Pickup Knife, Go to
// Bread, Slice Bread"). "Go to X" is a breadth-first search over (cell, yaw, pitch) using the
// model's walkable grid and the 8 navigation actions, ending in the first state from which
// X is in d.visible and within 1.5 m; the actions found are then executed with step().
// Nothing is teleported: the solver only ever calls step(). Waiting (heat) is done with
// LookUp/LookDown. Not a hot path (it copies Data to test goal states).
#pragma once

#include "kitchen/action.h"
#include "kitchen/data.h"
#include "kitchen/model.h"

namespace kitchen {

struct SolveResult {
  bool success;
  int steps;            // steps taken (d.step_count at the end)
  const char* failure;  // which script stage failed, or "" on success
};

// Called right after each step(m, d, action) the solver takes, before it looks at d again:
// `loadkit record --policy scripted` writes the action and the hashes of the step. The hook
// may observe() d (Rendered visibility rewrites d.visible there, and the solver then plans
// on what the agent would see, exactly as a replay with observe re-executes it); it must not
// change anything else.
struct SolveHook {
  void (*after_step)(void* ctx, Data& d, Action a, const StepResult& r) = nullptr;
  void* ctx = nullptr;
};

SolveResult solve(const Model& m, Data& d, const SolveHook* hook = nullptr);

// Navigates to a state where object id is visible and within reach, stepping d. Returns
// false when no such state is reachable (or the episode ended).
bool go_to(const Model& m, Data& d, int id, const SolveHook* hook = nullptr);
// go_to(id), then the interaction on it. Returns the step's action_ok.
bool act_on(const Model& m, Data& d, int id, ActionType a, const SolveHook* hook = nullptr);

}  // namespace kitchen
