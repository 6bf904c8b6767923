// The paper's eight tasks as one table of definitions: slug, goal, small objects, the
// fixtures that can be targeted, layout variations, the success predicate and the script
// of the scripted solver.
//
//   const kitchen::TaskDef& t = kitchen::task_def(kitchen::TaskId::ToastBread);
//   t.slug; t.goal;                                      // "toast-bread", one line for --help
//   for (int k = 0; k < t.objects.count; ++k) t.objects.types[k] ...   // small objects, id order
//   bool ok = kitchen::task_success(m, d);               // t.success on the model's task
//
// Adding a task: a name in LK_TASKS (kitchen/model.h), one row in kitchen/tasks.cc (its
// objects, fixtures, layout flags, predicate and script), and homes in kitchen/layout.cc
// for object types no task used before. Everything that lists or counts tasks (the CLI,
// `loadkit solve --list-tasks`, the tests) reads the table.
#pragma once

#include <cstdint>

#include "kitchen/action.h"
#include "kitchen/catalog.h"
#include "kitchen/data.h"
#include "kitchen/model.h"

namespace kitchen {

// Small objects per task: the largest list (slice-apple-potato-lettuce) has 11.
inline constexpr int kMaxTaskObjects = 16;
struct TaskObjects {
  ObjectType types[kMaxTaskObjects];
  int count;
};

// Interactable fixture types a task adds to those of every task (kitchen/layout.cc): the
// largest list (fill-cup) has 4.
inline constexpr int kMaxTaskFixtures = 6;
struct TaskFixtures {
  ObjectType types[kMaxTaskFixtures];
  int count;
};

// Layout variations of a task (TaskDef::layout bits), read by kitchen/layout.cc.
enum : std::uint8_t {
  kLayoutPreslicedLoaf = 1u << 0,   // the second Bread starts sliced, next to the toaster
  kLayoutSaladTable = 1u << 1,      // the Plate on the table; Tomato and Lettuce start sliced
  kLayoutAppleOnCounter = 1u << 2,  // the Apple on the counter instead of the table
};

// One stage of the scripted solver (kitchen/solver.h): go to the target and apply `action`
// on it, or wait for effects over time. `required` names the stage in SolveResult::failure
// when it must succeed; nullptr for the last interaction (the predicate decides).
// Type: the first active interactable object of `type` (lowest id); Pot ... DiningTable:
// the Model's named objects; KnobUnderPot: the knob of the burner the pot rests on (the
// stage fails with "pot is not on a burner" when it rests on none).
enum class ScriptTarget : std::uint8_t {
  Type,
  Pot,
  Plate,
  SinkBasin,
  Toaster,
  DiningTable,
  KnobUnderPot,
};
struct ScriptStep {
  bool wait;  // true: LookDown/LookUp until effects over time have happened
  ActionType action;
  ScriptTarget target;
  ObjectType type;
  const char* required;
};
// Stages per script: the longest (cook-potato) has 4.
inline constexpr int kMaxScriptSteps = 8;
struct TaskScript {
  ScriptStep steps[kMaxScriptSteps];
  int count;
};

struct TaskDef {
  TaskId id;
  const char* slug;
  const char* goal;  // one-line human description of the success predicate
  TaskObjects objects;
  TaskFixtures fixtures;
  std::uint8_t layout;  // kLayout* bits
  bool (*success)(const Model& m, const Data& d);
  TaskScript script;
};

// The row of a task; every TaskId has one (checked at compile time).
const TaskDef& task_def(TaskId task);

TaskObjects task_objects(TaskId task);
const char* task_goal(TaskId task);
// The task predicate on the current state (step() calls it after every action).
bool task_success(const Model& m, const Data& d);

}  // namespace kitchen
