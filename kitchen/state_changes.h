// What one step changed in the world, in words: the Data fields that differ between two
// states, named as `loadkit diff` names them, with object labels and readable values.
//
//   std::vector<kitchen::StateChange> c = kitchen::state_changes(m, before, after);
//   c[0].field;  // "sliced[31]"                 (kitchen::diff_fields' name and index)
//   c[0].text;   // "Bread_1.sliced false→true"
//   kitchen::object_label(m, 31);                // "Bread_1" (type + 1-based instance)
//
// Left out (they change on every step or only mirror other fields): rng, step_count, the
// aabb cache and velocities. A changed parent reads "Potato_1 inside Pot_1" (a receptacle
// with an interior) or "Potato_1 on CounterTop_2"; a moved object "Bread_1 moved (x, y, z)"
// in metres, two decimals; flags read false/true. Not a hot path (builds strings).
#pragma once

#include <string>
#include <vector>

#include "kitchen/data.h"
#include "kitchen/model.h"

namespace kitchen {

struct StateChange {
  std::string field;  // "sliced[31]", "agent_yaw": as diff_fields / field_report name it
  std::string text;   // "Bread_1.sliced false→true"
};

// "Bread_1": the type name and the instance number among objects of that type (id order).
std::string object_label(const Model& m, int id);

std::vector<StateChange> state_changes(const Model& m, const Data& before, const Data& after);

}  // namespace kitchen
