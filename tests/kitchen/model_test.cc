// kitchen/model.h + layout.cc: every task builds, the spawns are walkable, the counts are
// the paper's (appendix "Task Details").
#include "kitchen/model.h"

#include <gtest/gtest.h>

#include <map>

#include "kitchen/data.h"
#include "kitchen/step.h"
#include "kitchen/tasks.h"

namespace kitchen {
namespace {

TEST(Model, EveryTaskBuildsWithinCapacity) {
  for (int t = 0; t < kNumTasks; ++t) {
    const Model m = build_model(static_cast<TaskId>(t), {});
    EXPECT_GT(m.num_objects, 26) << task_slug(m.task);
    EXPECT_LE(m.num_objects, kMaxObjects);
  }
}

TEST(Model, SlugsRoundTripAndUnknownIsRejected) {
  for (int t = 0; t < kNumTasks; ++t) {
    TaskId id;
    ASSERT_TRUE(parse_task(task_slug(static_cast<TaskId>(t)), &id));
    EXPECT_EQ(static_cast<int>(id), t);
  }
  TaskId id;
  EXPECT_FALSE(parse_task("slice-banana", &id));
  EXPECT_FALSE(parse_task("", &id));
}

TEST(Model, EightyOneDistinctWalkableSpawns) {
  const Model m = build_model(TaskId::SliceBread, {});
  std::map<int, int> seen;
  for (int s = 0; s < kNumSpawns; ++s) {
    EXPECT_TRUE(m.walkable[m.spawn_cells[s]]);
    ++seen[m.spawn_cells[s]];
  }
  EXPECT_EQ(seen.size(), 81u);
}

TEST(Model, FurnitureBlocksWalking) {
  const Model m = build_model(TaskId::SliceBread, {});
  // a cell inside the dining table (x = -1.75, z = 0) and one by the north counter
  EXPECT_FALSE(m.walkable[cell_index(kGridHalf - 7, kGridHalf)]);
  EXPECT_FALSE(m.walkable[cell_index(kGridHalf, kGridHalf + 8)]);
  EXPECT_TRUE(m.walkable[cell_index(kGridHalf, kGridHalf + 6)]);  // z = 1.5 in front of it
}

// Interactable object counts per type, as listed in the paper's appendix.
std::map<std::string, int> interactable_counts(TaskId t) {
  const Model m = build_model(t, {});
  Data d;
  reset_at_spawn(m, d, 1, 0);
  std::map<std::string, int> c;
  for (int i = 0; i < m.num_objects; ++i)
    if (m.objects[i].interactable && d.active[i]) ++c[type_name(m.objects[i].type)];
  return c;
}

TEST(Model, ToastBreadCountsMatchThePaper) {
  const std::map<std::string, int> want = {
      {"BreadSliced", 5},   {"CounterTop", 3}, {"Bread", 2}, {"DiningTable", 1}, {"Microwave", 1},
      {"CoffeeMachine", 1}, {"Fridge", 1},     {"Egg", 1},   {"Cup", 1},         {"Pot", 1},
      {"Pan", 1},           {"Tomato", 1},     {"Knife", 1}, {"Toaster", 1}};
  EXPECT_EQ(interactable_counts(TaskId::ToastBread), want);
}

TEST(Model, MakeSaladCountsMatchThePaper) {
  const std::map<std::string, int> want = {
      {"TomatoSliced", 7}, {"LettuceSliced", 7}, {"CounterTop", 3}, {"Bread", 2},
      {"DiningTable", 1},  {"Microwave", 1},     {"Plate", 1},      {"CoffeeMachine", 1},
      {"Fridge", 1},       {"Spatula", 1},       {"Egg", 1},        {"Cup", 1},
      {"Pot", 1},          {"Pan", 1},           {"Tomato", 1},     {"Lettuce", 1},
      {"Knife", 1}};
  EXPECT_EQ(interactable_counts(TaskId::MakeSalad), want);
}

TEST(Model, InteractableTypeCountsMatchThePaper) {
  // the paper's "Interactable Object Types: N" per task = sum of its per-type counts
  const int want[kNumTasks] = {15, 17, 18, 21, 18, 21, 16, 32};
  for (int t = 0; t < kNumTasks; ++t) {
    int total = 0;
    for (const auto& [name, n] : interactable_counts(static_cast<TaskId>(t))) total += n;
    EXPECT_EQ(total, want[t]) << task_slug(static_cast<TaskId>(t));
  }
}

}  // namespace
}  // namespace kitchen
