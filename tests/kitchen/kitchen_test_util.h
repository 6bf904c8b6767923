// Helpers shared by the kitchen tests: find objects, walk to them and act, all through step().
#pragma once

#include <gtest/gtest.h>

#include "kitchen/data.h"
#include "kitchen/model.h"
#include "kitchen/rules.h"
#include "kitchen/solver.h"
#include "kitchen/step.h"

namespace kitchen::testing {

// lowest-id active object of a type, or -1
inline int find_type(const Model& m, const Data& d, ObjectType t, int nth = 0) {
  for (int i = 0; i < m.num_objects; ++i)
    if (d.active[i] && d.type[i] == t && nth-- == 0) return i;
  return -1;
}

inline int visible_index(const Data& d, int id) {
  for (int k = 0; k < static_cast<int>(d.visible.size()); ++k)
    if (d.visible[k] == id) return k;
  return -1;
}

// Walks to id (kitchen::go_to) and applies interaction a to it; returns the step result.
inline StepResult act(const Model& m, Data& d, ActionType a, int id) {
  EXPECT_GE(id, 0);
  EXPECT_TRUE(go_to(m, d, id)) << "cannot reach " << type_name(d.type[id]);
  return step(m, d, make_action(a, visible_index(d, id)));
}

// A step that changes nothing in the world (LookDown/LookUp alternate within the limits).
inline StepResult wait(const Model& m, Data& d) {
  return step(
      m, d,
      make_action(d.agent_pitch + 1 < kNumPitches ? ActionType::LookDown : ActionType::LookUp));
}

inline int active_count(const Model& m, const Data& d) {
  int n = 0;
  for (int i = 0; i < m.num_objects; ++i) n += d.active[i];
  return n;
}

}  // namespace kitchen::testing
