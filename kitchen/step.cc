// reset() and step(): navigation, the 8 interactions and the per-step bookkeeping.
#include "kitchen/step.h"

#include <stdexcept>

#include "kitchen/rules.h"
#include "kitchen/tasks.h"
#include "kitchen/visibility.h"

namespace kitchen {

namespace {

using T = ObjectType;

// grid direction of yaw index k: North, East, South, West
constexpr int kDx[4] = {0, 1, 0, -1};
constexpr int kDz[4] = {1, 0, -1, 0};

void carry_held(const Model& m, Data& d) {
  if (d.held_id == kNone) return;
  const engine::Vec3 target = hand_position(m, d);
  move_with_contents(m, d, d.held_id, target - d.pose[d.held_id].p);
}

Failure navigate(const Model& m, Data& d, ActionType a) {
  switch (a) {
    case ActionType::MoveAhead:
    case ActionType::MoveBack:
    case ActionType::MoveRight:
    case ActionType::MoveLeft: {
      int dir = d.agent_yaw;
      if (a == ActionType::MoveBack) dir += 2;
      if (a == ActionType::MoveRight) dir += 1;
      if (a == ActionType::MoveLeft) dir += 3;
      dir &= 3;
      const int ix = d.agent_ix + kDx[dir], iz = d.agent_iz + kDz[dir];
      if (ix < 0 || iz < 0 || ix >= kGridCells || iz >= kGridCells ||
          !m.walkable[cell_index(ix, iz)])
        return Failure::Blocked;
      d.agent_ix = static_cast<std::int8_t>(ix);
      d.agent_iz = static_cast<std::int8_t>(iz);
      break;
    }
    case ActionType::RotateRight:
      d.agent_yaw = static_cast<std::uint8_t>((d.agent_yaw + 1) & 3);
      break;
    case ActionType::RotateLeft:
      d.agent_yaw = static_cast<std::uint8_t>((d.agent_yaw + 3) & 3);
      break;
    case ActionType::LookUp:
      if (d.agent_pitch == 0) return Failure::PitchLimit;
      --d.agent_pitch;
      return Failure::None;  // the body did not move: nothing to carry
    case ActionType::LookDown:
      if (d.agent_pitch + 1 >= kNumPitches) return Failure::PitchLimit;
      ++d.agent_pitch;
      return Failure::None;
    default:
      return Failure::BadActionType;
  }
  carry_held(m, d);
  return Failure::None;
}

bool is_knob(const Data& d, int id) {
  return d.type[id] == T::StoveKnob;
}

Failure interact(const Model& m, Data& d, ActionType a, int id, bool* moved) {
  const std::uint16_t flags = catalog(d.type[id]).flags;
  switch (a) {
    case ActionType::Pickup: {
      if (d.held_id != kNone) return Failure::HandFull;
      if (!(flags & kPickupable)) return Failure::NotPickupable;
      if (inside_closed(m, d, id)) return Failure::InsideClosed;
      d.held[id] = 1;
      d.held_id = static_cast<std::uint16_t>(id);
      d.parent[id] = kNone;
      carry_held(m, d);
      *moved = true;
      return Failure::None;
    }
    case ActionType::Put: {
      if (d.held_id == kNone) return Failure::HandEmpty;
      if (!(flags & kReceptacle) || m.objects[id].regions.empty() ||
          (d.sliced[id] && m.objects[id].num_slices > 0))
        return Failure::NotReceptacle;
      if (id == d.held_id || is_ancestor(d, d.held_id, id)) return Failure::PutIntoSelf;
      if ((flags & kOpenable) && !d.open[id]) return Failure::ReceptacleClosed;
      if (!place_held(m, d, id)) return Failure::NoRoom;
      *moved = true;
      return Failure::None;
    }
    case ActionType::Open:
    case ActionType::Close: {
      if (!(flags & kOpenable)) return Failure::NotOpenable;
      const bool open = a == ActionType::Open;
      if (d.open[id] == open) return open ? Failure::AlreadyOpen : Failure::AlreadyClosed;
      d.open[id] = open;
      d.open_fraction[id] = open ? 1.0f : 0.0f;
      // opening a running microwave stops it (as in AI2-THOR)
      if (open && d.type[id] == T::Microwave) d.toggled[id] = 0;
      return Failure::None;
    }
    case ActionType::ToggleOn:
    case ActionType::ToggleOff: {
      if (!(flags & kToggleable)) return Failure::NotToggleable;
      const bool on = a == ActionType::ToggleOn;
      if (d.toggled[id] == on) return on ? Failure::AlreadyOn : Failure::AlreadyOff;
      if (on && d.type[id] == T::Microwave && d.open[id]) return Failure::MustBeClosed;
      d.toggled[id] = on;
      if (is_knob(d, id) && m.objects[id].link != kNone) d.toggled[m.objects[id].link] = on;
      return Failure::None;
    }
    case ActionType::Slice: {
      if (d.held_id == kNone || d.type[d.held_id] != T::Knife) return Failure::NeedsKnife;
      if (flags & kSliceable) {
        if (d.sliced[id]) return Failure::AlreadySliced;
        apply_slice(m, d, id);
        *moved = true;
        return Failure::None;
      }
      if (flags & kBreakable) {  // the knife cracks an egg (AI2-THOR's sliced egg)
        if (d.broken[id]) return Failure::AlreadySliced;
        d.broken[id] = 1;
        return Failure::None;
      }
      return Failure::NotSliceable;
    }
    case ActionType::Fill: {
      if (!(flags & kFillable)) return Failure::NotFillable;
      if (d.filled[id]) return Failure::AlreadyFilled;
      if (m.sink_basin == kNone || !is_ancestor(d, m.sink_basin, id)) return Failure::NotInSink;
      d.filled[id] = 1;
      return Failure::None;
    }
    default:
      return Failure::BadActionType;
  }
}

void reset_impl(const Model& m, Data& d, engine::Rng rng, int spawn) {
  clear(d);
  d.rng = rng;
  d.spawn = static_cast<std::uint16_t>(spawn);
  for (int i = 0; i < m.num_objects; ++i) {
    const ObjectSpec& s = m.objects[i];
    d.type[i] = s.type;
    d.active[i] = s.initially_active;
    d.pose[i] = s.pose0;
    d.parent[i] = kNone;
    d.open[i] = s.open0;
    d.open_fraction[i] = s.open0 ? 1.0f : 0.0f;
    d.dirty[i] = s.dirty0;
  }
  for (int i = m.num_objects; i < kMaxObjects; ++i) d.parent[i] = kNone;
  for (int i = 0; i < m.num_objects; ++i) refresh_bounds(m, d, i);
  for (int i = 0; i < m.num_objects; ++i)
    if (m.objects[i].sliced0) apply_slice(m, d, i);
  const int cell = m.spawn_cells[spawn];
  d.agent_ix = static_cast<std::int8_t>(cell / kGridCells);
  d.agent_iz = static_cast<std::int8_t>(cell % kGridCells);
  d.agent_yaw = 0;  // facing North, as in the paper
  d.agent_pitch = kPitchZeroIndex;
  d.held_id = kNone;
  update_containment(m, d);
  if (m.cfg.visibility == Visibility::Geometric) refresh_visible_geometric(m, d);
}

}  // namespace

const char* action_type_name(std::uint8_t type) {
  static const char* const kNames[kNumActionTypes] = {
      "MoveAhead",   "MoveBack",   "MoveRight", "MoveLeft", "LookUp", "LookDown",
      "RotateRight", "RotateLeft", "Pickup",    "Put",      "Open",   "Close",
      "ToggleOn",    "ToggleOff",  "Slice",     "Fill"};
  return type < kNumActionTypes ? kNames[type] : "?";
}

const char* failure_name(Failure f) {
  static const char* const kNames[] = {
#define LK_X(name) #name,
      LK_FAILURES(LK_X)
#undef LK_X
  };
  const unsigned i = static_cast<unsigned>(f);
  return i < sizeof(kNames) / sizeof(kNames[0]) ? kNames[i] : "?";
}

void reset(const Model& m, Data& d, std::uint64_t seed) {
  engine::Rng rng = engine::Rng::from_seed(seed);
  const int spawn = static_cast<int>(rng.below(kNumSpawns));
  reset_impl(m, d, rng, spawn);
}

void reset_at_spawn(const Model& m, Data& d, std::uint64_t seed, int spawn) {
  if (spawn < 0 || spawn >= kNumSpawns)
    throw std::out_of_range("kitchen: spawn index must be in 0..80");
  engine::Rng rng = engine::Rng::from_seed(seed);
  (void)rng.below(kNumSpawns);  // same RNG state as reset() with this seed
  reset_impl(m, d, rng, spawn);
}

StepResult step(const Model& m, Data& d, Action a) {
  StepResult r{};
  if (d.done) {
    r.done = true;
    r.success = d.success;
    r.failure = Failure::EpisodeOver;
    return r;
  }
  ++d.step_count;
  r.reward = -m.cfg.step_penalty;
  bool moved = false;
  Failure f = Failure::None;
  if (a.type >= kNumActionTypes) {
    f = Failure::BadActionType;
  } else if (is_navigation(a.type)) {
    f = navigate(m, d, static_cast<ActionType>(a.type));
  } else if (a.target >= d.visible.size()) {
    f = Failure::BadTarget;
  } else {
    const int id = d.visible[a.target];
    // in Rendered mode d.visible may be stale; never act on a gone or held object
    if (id >= m.num_objects || !d.active[id] || d.held[id] || !m.objects[id].interactable)
      f = Failure::BadTarget;
    else if (eye_distance(m, d, id) > kMaxInteractDist)
      f = Failure::TooFar;
    else
      f = interact(m, d, static_cast<ActionType>(a.type), id, &moved);
  }
  if (moved) update_containment(m, d);
  apply_time_rules(m, d);
  if (m.cfg.visibility == Visibility::Geometric) refresh_visible_geometric(m, d);
  r.action_ok = f == Failure::None;
  r.failure = f;
  d.last_failure = static_cast<std::uint8_t>(f);
  // success is reported (and rewarded) once: on the step the predicate first holds
  if (!d.success && task_success(m, d)) {
    d.success = 1;
    r.success = true;
    r.reward += m.cfg.success_reward;
    if (m.cfg.end_on_success) {
      d.done = 1;
      r.done = true;
    }
  }
  if (!d.done && static_cast<int>(d.step_count) >= m.cfg.max_steps) {
    d.done = 1;
    r.done = true;
    r.truncated = true;
  }
  return r;
}

}  // namespace kitchen
