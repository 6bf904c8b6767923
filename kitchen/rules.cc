// Placement, slicing, containment and the effects over time (docs/kitchen.md).
#include "kitchen/rules.h"

#include <algorithm>
#include <cmath>

#include "engine/collision.h"
#include "engine/contact_solver.h"
#include "kitchen/step.h"

namespace kitchen {

namespace {

using engine::Aabb;
using engine::Vec3;

struct Offsets {
  // candidate (i, j) cells of the placement grid, nearest to the centre first
  std::int8_t i[kPlacementGrid * kPlacementGrid], j[kPlacementGrid * kPlacementGrid];
};
const Offsets& offsets() {
  static const Offsets o = [] {
    Offsets r{};
    int n = 0, order[kPlacementGrid * kPlacementGrid];
    for (int k = 0; k < kPlacementGrid * kPlacementGrid; ++k) order[n++] = k;
    const int c = kPlacementGrid / 2;
    auto key = [&](int k) {
      const int di = k / kPlacementGrid - c, dj = k % kPlacementGrid - c;
      return di * di + dj * dj;
    };
    // full tie-break: squared distance, then cell index
    std::sort(order, order + n,
              [&](int a, int b) { return key(a) != key(b) ? key(a) < key(b) : a < b; });
    for (int k = 0; k < n; ++k) {
      r.i[k] = static_cast<std::int8_t>(order[k] / kPlacementGrid);
      r.j[k] = static_cast<std::int8_t>(order[k] % kPlacementGrid);
    }
    return r;
  }();
  return o;
}

Aabb merge(const Aabb& a, const Aabb& b) {
  return {{std::min(a.lo.x, b.lo.x), std::min(a.lo.y, b.lo.y), std::min(a.lo.z, b.lo.z)},
          {std::max(a.hi.x, b.hi.x), std::max(a.hi.y, b.hi.y), std::max(a.hi.z, b.hi.z)}};
}
Aabb shifted(const Aabb& a, Vec3 d) {
  return {a.lo + d, a.hi + d};
}

// Does moving the set {id and its contents} by delta make it touch anything else?
bool collides_moved(const Model& m, const Data& d, int id, Vec3 delta) {
  for (int a = 0; a < m.num_objects; ++a) {
    if (!d.active[a] || !(a == id || is_ancestor(d, id, a))) continue;
    const Aabb ba = shifted(d.aabb[a], delta);
    const engine::Pose pa{d.pose[a].p + delta, d.pose[a].q};
    for (int b = 0; b < m.num_objects; ++b) {
      if (!d.active[b] || b == id || is_ancestor(d, id, b)) continue;
      if (!engine::overlaps(ba, d.aabb[b])) continue;
      if (engine::overlap(object_shape(m, d, a), pa, object_shape(m, d, b), d.pose[b])) return true;
    }
  }
  return false;
}

// Drops the set {id and its contents} onto what is below it (engine::drop_to_rest), then
// leaves kRestGap between it and its support.
void settle(const Model& m, Data& d, int id) {
  engine::Body moving[kMaxObjects];
  engine::Body others[kMaxObjects];
  int nm = 0, no = 0;
  Aabb swept{{0, 0, 0}, {0, 0, 0}};
  bool first = true;
  for (int a = 0; a < m.num_objects; ++a) {
    if (!d.active[a] || !(a == id || is_ancestor(d, id, a))) continue;
    moving[nm++] = {&object_shape(m, d, a), d.pose[a], static_cast<std::uint16_t>(a)};
    swept = first ? d.aabb[a] : merge(swept, d.aabb[a]);
    first = false;
  }
  swept.lo.y -= 2 * kDropHeight;
  for (int b = 0; b < m.num_objects; ++b) {
    if (!d.active[b] || b == id || is_ancestor(d, id, b) || !engine::overlaps(swept, d.aabb[b]))
      continue;
    others[no++] = {&object_shape(m, d, b), d.pose[b], static_cast<std::uint16_t>(b)};
  }
  const engine::DropResult r = engine::drop_to_rest(moving, nm, others, no, engine::DropConfig{});
  move_with_contents(m, d, id, Vec3{0, r.dy + kRestGap, 0});
  for (int a = 0; a < m.num_objects; ++a)
    if (a == id || is_ancestor(d, id, a)) d.vel[a] = {0, -r.speed, 0};
}

}  // namespace

const engine::Compound& object_shape(const Model& m, const Data& d, int id) {
  const ObjectSpec& s = m.objects[id];
  if (d.sliced[id] && s.num_slices > 0) return catalog(catalog(s.type).slice_type).shape;
  return s.shape;
}

void refresh_bounds(const Model& m, Data& d, int id) {
  // fixtures keep their layout bounds (the sink basin's are its cavity, not its floor slab)
  if (catalog(m.objects[id].type).flags & kStatic) {
    d.aabb[id] = {d.pose[id].p - m.objects[id].half, d.pose[id].p + m.objects[id].half};
    return;
  }
  d.aabb[id] = engine::world_aabb(object_shape(m, d, id), d.pose[id]);
}

bool is_ancestor(const Data& d, int anc, int id) {
  // depth is bounded by kMaxObjects even if a cycle slipped in
  int p = d.parent[id];
  for (int k = 0; k < kMaxObjects && p != kNone; ++k) {
    if (p == anc) return true;
    p = d.parent[p];
  }
  return false;
}

bool held_ancestor(const Data& d, int id) {
  int p = d.parent[id];
  for (int k = 0; k < kMaxObjects && p != kNone; ++k) {
    if (d.held[p]) return true;
    p = d.parent[p];
  }
  return false;
}

bool inside_closed(const Model& m, const Data& d, int id) {
  int p = d.parent[id];
  for (int k = 0; k < kMaxObjects && p != kNone; ++k) {
    if ((catalog(m.objects[p].type).flags & kOpenable) && !d.open[p]) return true;
    p = d.parent[p];
  }
  return false;
}

void move_with_contents(const Model& m, Data& d, int id, Vec3 delta) {
  for (int a = 0; a < m.num_objects; ++a) {
    if (a != id && !is_ancestor(d, id, a)) continue;
    d.pose[a].p = d.pose[a].p + delta;
    refresh_bounds(m, d, a);
  }
}

void update_containment(const Model& m, Data& d) {
  for (int i = 0; i < m.num_objects; ++i) {
    if (!d.active[i] || d.held[i] || (catalog(d.type[i]).flags & kStatic)) {
      d.parent[i] = kNone;
      continue;
    }
    const Aabb& bi = d.aabb[i];
    const Vec3 bottom{(bi.lo.x + bi.hi.x) * 0.5f, bi.lo.y, (bi.lo.z + bi.hi.z) * 0.5f};
    int best = kNone;
    float best_floor = -1e30f;
    for (int r = 0; r < m.num_objects; ++r) {
      if (r == i || !d.active[r] || m.objects[r].regions.empty()) continue;
      if (d.sliced[r] && m.objects[r].num_slices > 0) continue;
      const Vec3 o = d.pose[r].p;
      for (const Region& g : m.objects[r].regions) {
        const float floor = o.y + g.lo.y;
        if (bottom.y < floor - kRestTolerance || bottom.y > floor + kRestTolerance) continue;
        if (bottom.x < o.x + g.lo.x || bottom.x > o.x + g.hi.x) continue;
        if (bottom.z < o.z + g.lo.z || bottom.z > o.z + g.hi.z) continue;
        if (g.kind == RegionKind::Interior) {
          const float e = 1e-4f;
          if (bi.lo.x < o.x + g.lo.x - e || bi.hi.x > o.x + g.hi.x + e ||
              bi.lo.z < o.z + g.lo.z - e || bi.hi.z > o.z + g.hi.z + e ||
              bi.hi.y > o.y + g.hi.y + e)
            continue;
        }
        // the highest floor wins (plate over counter), then the lowest id
        if (floor > best_floor) {
          best_floor = floor;
          best = r;
        }
      }
    }
    d.parent[i] = static_cast<std::uint16_t>(best);
  }
}

bool place_held(const Model& m, Data& d, int r) {
  const int id = d.held_id;
  if (id == kNone) return false;
  // bounds of the held set relative to the held object's origin
  Aabb set = d.aabb[id];
  for (int a = 0; a < m.num_objects; ++a)
    if (d.active[a] && is_ancestor(d, id, a)) set = merge(set, d.aabb[a]);
  const Vec3 origin = d.pose[id].p;
  const Aabb rel = shifted(set, Vec3{0, 0, 0} - origin);
  const Aabb own = shifted(d.aabb[id], Vec3{0, 0, 0} - origin);
  const Offsets& off = offsets();
  const Vec3 ro = d.pose[r].p;
  for (const Region& g : m.objects[r].regions) {
    // the range of the held object's origin (x, z) over this region
    float x0 = ro.x + g.lo.x, x1 = ro.x + g.hi.x, z0 = ro.z + g.lo.z, z1 = ro.z + g.hi.z;
    const float own_cx = (own.lo.x + own.hi.x) * 0.5f, own_cz = (own.lo.z + own.hi.z) * 0.5f;
    if (g.kind == RegionKind::Interior) {
      x0 -= rel.lo.x, x1 -= rel.hi.x, z0 -= rel.lo.z, z1 -= rel.hi.z;
    } else {
      x0 -= own_cx, x1 -= own_cx, z0 -= own_cz, z1 -= own_cz;
    }
    if (x1 < x0 || z1 < z0) continue;
    const float floor = ro.y + g.lo.y;
    const float oy = floor + kRestGap - own.lo.y;  // origin height with the bottom at rest
    if (oy + rel.hi.y > ro.y + g.hi.y) continue;   // no headroom
    for (int k = 0; k < kPlacementGrid * kPlacementGrid; ++k) {
      const float fx = static_cast<float>(off.i[k]) / (kPlacementGrid - 1);
      const float fz = static_cast<float>(off.j[k]) / (kPlacementGrid - 1);
      const Vec3 target{x0 + (x1 - x0) * fx, oy, z0 + (z1 - z0) * fz};
      const Vec3 delta = target - origin;
      if (collides_moved(m, d, id, delta)) continue;
      // free at rest: release it kDropHeight higher and let it fall onto the support
      const Vec3 release = delta + Vec3{0, kDropHeight, 0};
      if (collides_moved(m, d, id, release)) {
        move_with_contents(m, d, id, delta);  // no room to drop: set it down directly
      } else {
        move_with_contents(m, d, id, release);
        settle(m, d, id);
      }
      d.held[id] = 0;
      d.held_id = kNone;
      return true;
    }
  }
  return false;
}

void apply_slice(const Model& m, Data& d, int id) {
  const ObjectSpec& s = m.objects[id];
  const int n = s.num_slices;
  const Vec3 p = d.pose[id].p;
  const float hx = d.aabb[id].hi.x - p.x;
  const float w = 2 * hx / static_cast<float>(n + 1);
  for (int k = 0; k < n; ++k) {
    const int sid = s.first_slice + k;
    d.active[sid] = 1;
    d.pose[sid] = {{p.x - hx + w * (static_cast<float>(k) + 0.5f), p.y, p.z},
                   engine::quat_identity()};
    d.cooked[sid] = d.cooked[id];
    d.temperature[sid] = d.temperature[id];
    d.heat_steps[sid] = d.heat_steps[id];
    d.parent[sid] = d.parent[id];
    refresh_bounds(m, d, sid);
  }
  d.sliced[id] = 1;
  d.pose[id].p.x = p.x + hx - w * 0.5f;
  refresh_bounds(m, d, id);
}

void apply_time_rules(const Model& m, Data& d) {
  using T = ObjectType;
  bool faucet_on = false;
  for (int i = 0; i < m.num_objects; ++i) faucet_on |= d.type[i] == T::Faucet && d.toggled[i];
  for (int i = 0; i < m.num_objects; ++i) {
    if (!d.active[i] || (catalog(d.type[i]).flags & kStatic)) continue;
    bool heated = false, toasted = false, chilled = false, in_basin = false, under_coffee = false;
    int p = d.parent[i];
    for (int k = 0; k < kMaxObjects && p != kNone; ++k) {
      switch (d.type[p]) {
        case T::StoveBurner:
          heated |= d.toggled[p] != 0;
          break;
        case T::Toaster:
          heated |= d.toggled[p] != 0;
          toasted |= d.toggled[p] != 0;
          break;
        case T::Microwave:
          heated |= d.toggled[p] && !d.open[p];
          break;
        case T::Fridge:
          chilled |= !d.open[p];
          break;
        case T::SinkBasin:
          in_basin = true;
          break;
        case T::CoffeeMachine:
          under_coffee |= k == 0 && d.toggled[p];
          break;
        default:
          break;
      }
      p = d.parent[p];
    }
    const std::uint16_t flags = catalog(d.type[i]).flags;
    if (heated) {
      d.temperature[i] = 1;
      d.warm_steps[i] = 0;
      d.cold_steps[i] = 0;
      if (d.heat_steps[i] < 0xFFFF) ++d.heat_steps[i];
      // bread slices toast only in the toaster (as in AI2-THOR); the rest cook on any heat
      const bool can_cook = (flags & kCookable) && (d.type[i] != T::BreadSliced || toasted);
      if (can_cook && d.heat_steps[i] >= kCookSteps) d.cooked[i] = 1;
    } else if (chilled) {
      if (d.cold_steps[i] < 0xFFFF) ++d.cold_steps[i];
      if (d.cold_steps[i] >= kChillSteps) {
        d.temperature[i] = 2;
        d.warm_steps[i] = 0;
      }
    } else {
      d.cold_steps[i] = 0;
      if (d.temperature[i] != 0 && ++d.warm_steps[i] >= kRoomSteps) {
        d.temperature[i] = 0;
        d.warm_steps[i] = 0;
      }
    }
    if (in_basin && faucet_on) {
      d.dirty[i] = 0;
      if (flags & kFillable) d.filled[i] = 1;
    }
    if (under_coffee && (flags & kFillable)) d.filled[i] = 1;
  }
}

}  // namespace kitchen
