// Step changes in words (see state_changes.h).
#include "kitchen/state_changes.h"

#include <cstdio>
#include <cstring>

#include "kitchen/action.h"
#include "kitchen/catalog.h"

namespace kitchen {
namespace {

bool is(const char* field, const char* name) {
  return std::strcmp(field, name) == 0;
}

// Fields that change on every step or only mirror others (see the header).
bool left_out(const char* field) {
  return is(field, "rng") || is(field, "step_count") || is(field, "aabb") || is(field, "vel");
}

bool is_flag(const char* field) {
  static const char* const kFlags[] = {"active", "held",   "toggled", "open", "cooked", "sliced",
                                       "broken", "filled", "dirty",   "done", "success"};
  for (const char* f : kFlags)
    if (is(field, f)) return true;
  return false;
}

std::string object_or_nothing(const Model& m, std::uint16_t id) {
  return id == kNone || id >= m.num_objects ? std::string("nothing") : object_label(m, id);
}

std::string temperature_name(std::uint8_t t) {
  return t == 1 ? "Hot" : t == 2 ? "Cold" : "RoomTemp";
}

std::string yaw_name(std::uint8_t y) {
  static const char* const kYaw[4] = {"North", "East", "South", "West"};
  return y < 4 ? kYaw[y] : std::to_string(y);
}

std::string pitch_name(std::uint8_t p) {
  return std::to_string(30 * (static_cast<int>(p) - 2)) + "°";
}

std::string visible_list(const Model& m, const VisibleList& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? " " : "") + object_or_nothing(m, v[i]);
  return s + "]";
}

std::string metres(const engine::Vec3& p) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.2f, %.2f, %.2f)", static_cast<double>(p.x),
                static_cast<double>(p.y), static_cast<double>(p.z));
  return b;
}

// "a→b" for a per-object field of object i.
// The value of a per-object flag field (is_flag) of object i.
std::uint8_t flag_value(const Data& d, const char* field, int i) {
  const std::uint8_t* const kArrays[] = {d.active, d.held,   d.toggled, d.open, d.cooked,
                                         d.sliced, d.broken, d.filled,  d.dirty};
  static const char* const kNames[] = {"active", "held",   "toggled", "open", "cooked",
                                       "sliced", "broken", "filled",  "dirty"};
  for (int k = 0; k < 9; ++k)
    if (is(field, kNames[k])) return kArrays[k][i];
  return 0;
}

// "a" of "a→b" for a per-object field of object i.
std::string object_value(const Data& d, const char* field, int i) {
  if (is_flag(field)) return flag_value(d, field, i) ? "true" : "false";
  if (is(field, "temperature")) return temperature_name(d.temperature[i]);
  if (is(field, "type")) return type_name(d.type[i]);
  if (is(field, "open_fraction")) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", static_cast<double>(d.open_fraction[i]));
    return b;
  }
  if (is(field, "heat_steps")) return std::to_string(d.heat_steps[i]);
  if (is(field, "warm_steps")) return std::to_string(d.warm_steps[i]);
  if (is(field, "cold_steps")) return std::to_string(d.cold_steps[i]);
  return "?";
}

std::string scalar_value(const Model& m, const Data& d, const char* field) {
  if (is_flag(field))
    return is(field, "done") ? (d.done ? "true" : "false") : (d.success ? "true" : "false");
  if (is(field, "spawn")) return std::to_string(d.spawn);
  if (is(field, "agent_ix")) return std::to_string(d.agent_ix);
  if (is(field, "agent_iz")) return std::to_string(d.agent_iz);
  if (is(field, "agent_yaw")) return yaw_name(d.agent_yaw);
  if (is(field, "agent_pitch")) return pitch_name(d.agent_pitch);
  if (is(field, "held_id")) return object_or_nothing(m, d.held_id);
  if (is(field, "last_failure")) return failure_name(static_cast<Failure>(d.last_failure));
  if (is(field, "visible")) return visible_list(m, d.visible);
  return "?";
}

std::string relation(const Model& m, const Data& d, int i) {
  const std::uint16_t p = d.parent[i];
  const std::string self = object_label(m, i);
  if (p == kNone || p >= m.num_objects)
    return self + (d.held[i] ? " in hand" : " rests on nothing");
  const Regions& r = m.objects[p].regions;
  const bool inside = !r.empty() && r[0].kind == RegionKind::Interior;
  return self + (inside ? " inside " : " on ") + object_label(m, p);
}

}  // namespace

std::string object_label(const Model& m, int id) {
  if (id < 0 || id >= m.num_objects) return "object" + std::to_string(id);
  const ObjectType t = m.objects[id].type;
  int n = 1;
  for (int k = 0; k < id; ++k) n += m.objects[k].type == t ? 1 : 0;
  return std::string(type_name(t)) + "_" + std::to_string(n);
}

std::vector<StateChange> state_changes(const Model& m, const Data& before, const Data& after) {
  std::vector<StateChange> out;
  diff_fields(before, after, [&](const char* field, int index) {
    if (left_out(field)) return;
    StateChange c;
    c.field = index >= 0 ? std::string(field) + "[" + std::to_string(index) + "]" : field;
    if (index < 0) {
      c.text = std::string(field) + " " + scalar_value(m, before, field) + "→" +
               scalar_value(m, after, field);
    } else if (is(field, "parent")) {
      c.text = relation(m, after, index);
    } else if (is(field, "pose")) {
      c.text = object_label(m, index) + " moved " + metres(after.pose[index].p);
    } else {
      c.text = object_label(m, index) + "." + field + " " + object_value(before, field, index) +
               "→" + object_value(after, field, index);
    }
    out.push_back(std::move(c));
  });
  return out;
}

}  // namespace kitchen
