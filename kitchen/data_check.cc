// kitchen/data_check.h: is a Data read from bytes a state the kitchen can be in?
#include "kitchen/data_check.h"

#include <cmath>
#include <cstring>
#include <memory>

#include "kitchen/action.h"
#include "kitchen/catalog.h"
#include "kitchen/rules.h"

namespace kitchen {

namespace {

// Objects never leave the room (docs/reliability.md "Invariants"): |x|, |z| <= the room's
// half width plus this margin, and y in [-margin, kMaxY].
constexpr float kRoomMargin = 0.1f;
constexpr float kMaxY = 2.6f;
// Settling velocities are small; anything beyond this many m/s is not a kitchen's.
constexpr float kMaxSpeed = 100.0f;

constexpr int kNumFailures = 0
#define LK_X(name) +1
    LK_FAILURES(LK_X)
#undef LK_X
    ;

bool fail(std::string* why, const std::string& what) {
  *why = what;
  return false;
}

std::string at(const char* field, int i) {
  return std::string(field) + "[" + std::to_string(i) + "]";
}

bool finite(engine::Vec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

bool in_room(engine::Vec3 p) {
  const float half = kRoomHalf + kRoomMargin;
  return std::fabs(p.x) <= half && std::fabs(p.z) <= half && p.y >= -kRoomMargin && p.y <= kMaxY;
}

template <class T>
bool all_zero(const T* a, int from) {
  for (int i = from; i < kMaxObjects; ++i) {
    const unsigned char* b = reinterpret_cast<const unsigned char*>(&a[i]);
    for (std::size_t k = 0; k < sizeof(T); ++k)
      if (b[k] != 0) return false;
  }
  return true;
}

bool same_bits(const void* a, const void* b, std::size_t n) {
  return std::memcmp(a, b, n) == 0;
}

// Indices, flags and ranges of each object and of the scalars: nothing below reads an
// array through a value that is not checked here first.
bool check_ranges(const Model& m, const Data& d, std::string* why) {
  int held = 0;
  for (int i = 0; i < m.num_objects; ++i) {
    const ObjectSpec& s = m.objects[i];
    if (d.type[i] != s.type) return fail(why, at("type", i) + " is not the model's object");
    const std::uint8_t flags[] = {d.active[i], d.held[i],   d.toggled[i], d.open[i], d.cooked[i],
                                  d.sliced[i], d.broken[i], d.filled[i],  d.dirty[i]};
    for (const std::uint8_t f : flags)
      if (f > 1) return fail(why, "a flag of object " + std::to_string(i) + " is not 0 or 1");
    if (d.temperature[i] > 2) return fail(why, at("temperature", i) + " is not 0, 1 or 2");
    if (d.parent[i] != kNone && d.parent[i] >= m.num_objects)
      return fail(why, at("parent", i) + " = " + std::to_string(d.parent[i]) + " is not an object");
    if (!(d.open_fraction[i] >= 0.0f && d.open_fraction[i] <= 1.0f))
      return fail(why, at("open_fraction", i) + " is not in [0, 1]");
    const engine::Pose& p = d.pose[i];
    if (!finite(p.p) || !in_room(p.p)) return fail(why, at("pose", i) + " is not inside the room");
    if (!same_bits(&p.q, &s.pose0.q, sizeof p.q)) return fail(why, at("pose", i) + " is rotated");
    if ((catalog(s.type).flags & kStatic) && !same_bits(&p.p, &s.pose0.p, sizeof p.p))
      return fail(why, at("pose", i) + ": furniture is not where the layout put it");
    if (!finite(d.vel[i]) || std::fabs(d.vel[i].x) > kMaxSpeed ||
        std::fabs(d.vel[i].y) > kMaxSpeed || std::fabs(d.vel[i].z) > kMaxSpeed)
      return fail(why, at("vel", i) + " is not a settling velocity");
    // slice slots exist exactly when their object is sliced; other objects always exist
    const bool should = s.slice_of == kNone || (s.slice_of < m.num_objects && d.sliced[s.slice_of]);
    if (d.active[i] != (should ? 1 : 0))
      return fail(why, at("active", i) + " contradicts its object's slicing");
    if (d.held[i] && !d.active[i]) return fail(why, at("held", i) + " is an absent object");
    held += d.held[i];
  }
  if (held > 1) return fail(why, "more than one object is held");
  if (d.held_id == kNone ? held != 0 : d.held_id >= m.num_objects || !d.held[d.held_id])
    return fail(why, "held_id " + std::to_string(d.held_id) + " contradicts held[]");
    // entries past the model's objects are as reset() leaves them
#define LK_X(name, T)                                                        \
  if (!all_zero(d.name, m.num_objects) && std::strcmp(#name, "parent") != 0) \
    return fail(why, std::string(#name) + " past the model's objects is not zero");
  LK_OBJECT_FIELDS(LK_X)
#undef LK_X
  for (int i = m.num_objects; i < kMaxObjects; ++i)
    if (d.parent[i] != kNone) return fail(why, at("parent", i) + " past the model's objects");
  if (d.agent_ix < 0 || d.agent_ix >= kGridCells || d.agent_iz < 0 || d.agent_iz >= kGridCells ||
      !m.walkable[cell_index(d.agent_ix, d.agent_iz)])
    return fail(why, "the agent's cell is not a walkable cell of the grid");
  if (d.agent_yaw >= 4) return fail(why, "agent_yaw is not 0..3");
  if (d.agent_pitch >= kNumPitches) return fail(why, "agent_pitch is not 0..4");
  if (d.spawn >= kNumSpawns) return fail(why, "spawn is not 0..80");
  if (d.done > 1 || d.success > 1) return fail(why, "done or success is not 0 or 1");
  if (d.last_failure >= kNumFailures) return fail(why, "last_failure is not a failure code");
  if (d.step_count > static_cast<std::uint32_t>(m.cfg.max_steps))
    return fail(why, "step_count is beyond the step limit");
  if (d.visible.size() > kMaxVisible) return fail(why, "the visible list is longer than 20");
  for (std::size_t k = 0; k < d.visible.size(); ++k)
    if (d.visible[k] >= m.num_objects)
      return fail(why, "visible[" + std::to_string(k) + "] is not an object");
  return true;
}

}  // namespace

bool check_data(const Model& m, const Data& d, std::string* why) {
  if (!check_ranges(m, d, why)) return false;
  // the caches hold what a recomputation from the poses gives
  auto e = std::make_unique<Data>(d);
  for (int i = 0; i < m.num_objects; ++i) {
    refresh_bounds(m, *e, i);
    if (!same_bits(&e->aabb[i], &d.aabb[i], sizeof d.aabb[i]))
      return fail(why, at("aabb", i) + " is not the object's bounds");
  }
  update_containment(m, *e);
  for (int i = 0; i < m.num_objects; ++i)
    if (e->parent[i] != d.parent[i])
      return fail(why, at("parent", i) + " is not the receptacle the object rests on");
  for (int i = 0; i < m.num_objects; ++i) {
    int p = d.parent[i], hops = 0;
    while (p != kNone && hops <= kMaxObjects) p = d.parent[p], ++hops;
    if (hops > kMaxObjects)
      return fail(why, "containment has a cycle through object " + std::to_string(i));
  }
  return true;
}

}  // namespace kitchen
