// The paper's eight tasks: their small-object lists and success predicates.
//
//   kitchen::TaskObjects o = kitchen::task_objects(kitchen::TaskId::ToastBread);
//   for (int k = 0; k < o.count; ++k) o.types[k] ...     // small objects, in id order
//   bool ok = kitchen::task_success(m, d);                 // kitchen/step.h
//
// Fixtures (counters, fridge, ...) are in every kitchen; which of them are interactable per
// task is decided in kitchen/layout.cc from the same appendix lists.
#pragma once

#include "kitchen/catalog.h"
#include "kitchen/model.h"

namespace kitchen {

// Small objects per task: the largest list (slice-apple-potato-lettuce) has 11.
inline constexpr int kMaxTaskObjects = 16;
struct TaskObjects {
  ObjectType types[kMaxTaskObjects];
  int count;
};
TaskObjects task_objects(TaskId task);
// One-line human description of the success predicate (for --help and docs).
const char* task_goal(TaskId task);

}  // namespace kitchen
