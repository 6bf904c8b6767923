// Scripted solvers over the public step() API (see solver.h).
#include "kitchen/solver.h"

#include <cstring>

#include "kitchen/step.h"
#include "kitchen/tasks.h"
#include "kitchen/visibility.h"

namespace kitchen {

namespace {

using T = ObjectType;

constexpr int kDx[4] = {0, 1, 0, -1};
constexpr int kDz[4] = {1, 0, -1, 0};
constexpr int kStates = kGridCells * kGridCells * 4 * kNumPitches;

int state_of(int ix, int iz, int yaw, int pitch) {
  return ((ix * kGridCells + iz) * 4 + yaw) * kNumPitches + pitch;
}

bool reachable_goal(const Model& m, Data& probe, int id, int ix, int iz, int yaw, int pitch) {
  probe.agent_ix = static_cast<std::int8_t>(ix);
  probe.agent_iz = static_cast<std::int8_t>(iz);
  probe.agent_yaw = static_cast<std::uint8_t>(yaw);
  probe.agent_pitch = static_cast<std::uint8_t>(pitch);
  if (eye_distance(m, probe, id) > kMaxInteractDist) return false;
  refresh_visible_geometric(m, probe);
  for (std::uint16_t v : probe.visible)
    if (v == id) return true;
  return false;
}

int visible_index(const Data& d, int id) {
  for (int k = 0; k < static_cast<int>(d.visible.size()); ++k)
    if (d.visible[k] == id) return k;
  return -1;
}

// first active object of a type (lowest id), or -1
int find(const Model& m, const Data& d, T type, int skip = -1) {
  for (int i = 0; i < m.num_objects; ++i)
    if (i != skip && d.active[i] && d.type[i] == type && m.objects[i].interactable) return i;
  return -1;
}

// Every step of the solver goes through here, so a hook sees all of them.
StepResult hooked_step(const Model& m, Data& d, Action a, const SolveHook* hook) {
  const StepResult r = step(m, d, a);
  if (hook != nullptr && hook->after_step != nullptr) hook->after_step(hook->ctx, d, a, r);
  return r;
}

}  // namespace

bool go_to(const Model& m, Data& d, int id, const SolveHook* hook) {
  if (d.done || id < 0) return false;
  if (visible_index(d, id) >= 0 && eye_distance(m, d, id) <= kMaxInteractDist) return true;
  // BFS over (cell, yaw, pitch); the held object and the world do not change while moving
  static thread_local Data probe;
  probe = d;
  static thread_local int prev[kStates];
  static thread_local std::uint8_t how[kStates];
  static thread_local int queue[kStates];
  for (int s = 0; s < kStates; ++s) prev[s] = -2;
  int head = 0, tail = 0, goal = -1;
  const int start = state_of(d.agent_ix, d.agent_iz, d.agent_yaw, d.agent_pitch);
  prev[start] = -1;
  queue[tail++] = start;
  while (head < tail && goal < 0) {
    const int s = queue[head++];
    const int pitch = s % kNumPitches, yaw = (s / kNumPitches) % 4, cell = s / (kNumPitches * 4);
    const int ix = cell / kGridCells, iz = cell % kGridCells;
    if (reachable_goal(m, probe, id, ix, iz, yaw, pitch)) {
      goal = s;
      break;
    }
    for (int a = 0; a < kNumNavActions; ++a) {
      int nx = ix, nz = iz, ny = yaw, np = pitch;
      switch (static_cast<ActionType>(a)) {
        case ActionType::MoveAhead:
          nx += kDx[yaw], nz += kDz[yaw];
          break;
        case ActionType::MoveBack:
          nx -= kDx[yaw], nz -= kDz[yaw];
          break;
        case ActionType::MoveRight:
          nx += kDx[(yaw + 1) & 3], nz += kDz[(yaw + 1) & 3];
          break;
        case ActionType::MoveLeft:
          nx += kDx[(yaw + 3) & 3], nz += kDz[(yaw + 3) & 3];
          break;
        case ActionType::LookUp:
          np -= 1;
          break;
        case ActionType::LookDown:
          np += 1;
          break;
        case ActionType::RotateRight:
          ny = (yaw + 1) & 3;
          break;
        case ActionType::RotateLeft:
          ny = (yaw + 3) & 3;
          break;
        default:
          break;
      }
      if (np < 0 || np >= kNumPitches) continue;
      if (nx < 0 || nz < 0 || nx >= kGridCells || nz >= kGridCells ||
          !m.walkable[cell_index(nx, nz)])
        continue;
      const int t = state_of(nx, nz, ny, np);
      if (prev[t] != -2) continue;
      prev[t] = s;
      how[t] = static_cast<std::uint8_t>(a);
      queue[tail++] = t;
    }
  }
  if (goal < 0) return false;
  // replay the path with step()
  int path[kStates];
  int n = 0;
  for (int s = goal; prev[s] != -1; s = prev[s]) path[n++] = how[s];
  for (int k = n - 1; k >= 0; --k) {
    const StepResult r = hooked_step(m, d, make_action(static_cast<ActionType>(path[k])), hook);
    if (r.done || !r.action_ok) return false;
  }
  return visible_index(d, id) >= 0;
}

bool act_on(const Model& m, Data& d, int id, ActionType a, const SolveHook* hook) {
  if (!go_to(m, d, id, hook)) return false;
  const int k = visible_index(d, id);
  if (k < 0) return false;
  const StepResult r = hooked_step(m, d, make_action(a, k), hook);
  return r.action_ok;
}

namespace {

// The object a script stage acts on, or -1 (go_to then fails); *why is set when the
// stage cannot even name its target.
int script_target(const Model& m, const Data& d, const ScriptStep& s, const char** why) {
  switch (s.target) {
    case ScriptTarget::Type:
      return find(m, d, s.type);
    case ScriptTarget::Pot:
      return m.pot;
    case ScriptTarget::Plate:
      return m.plate;
    case ScriptTarget::SinkBasin:
      return m.sink_basin;
    case ScriptTarget::Toaster:
      return m.toaster;
    case ScriptTarget::DiningTable:
      return m.dining_table;
    case ScriptTarget::KnobUnderPot: {
      const int burner = d.parent[m.pot];
      if (burner == kNone || d.type[burner] != T::StoveBurner) {
        *why = "pot is not on a burner";
        return -1;
      }
      return m.objects[burner].link;
    }
  }
  return -1;
}

}  // namespace

SolveResult solve(const Model& m, Data& d, const SolveHook* hook) {
  SolveResult res{false, 0, ""};
  auto fail = [&](const char* why) {
    res.success = d.success != 0;
    res.steps = static_cast<int>(d.step_count);
    res.failure = res.success ? "" : why;
    return res;
  };
  const TaskScript& script = task_def(m.task).script;
  for (int k = 0; k < script.count; ++k) {
    const ScriptStep& s = script.steps[k];
    if (s.wait) {
      // effects over time (heat): LookDown/LookUp never change the world
      for (int w = 0; w < 2 * 20 && !d.done; ++w)
        hooked_step(m, d,
                    make_action(d.agent_pitch + 1 < kNumPitches ? ActionType::LookDown
                                                                : ActionType::LookUp),
                    hook);
      continue;
    }
    const char* why = nullptr;
    const int id = script_target(m, d, s, &why);
    if (why != nullptr) return fail(why);
    const bool ok = act_on(m, d, id, s.action, hook);
    // a required stage that fails ends the script, unless the task is already done
    if (s.required != nullptr && !ok && !d.success) return fail(s.required);
  }
  return fail("task predicate not reached");
}

}  // namespace kitchen
