// kitchen/tasks: the task table is complete and consistent, and the layout and the solver
// read it (a row's fixtures are the interactable ones, its script is what solve() runs).
#include "kitchen/tasks.h"

#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <stdexcept>
#include <string>

#include "kitchen/solver.h"
#include "kitchen/step.h"

namespace kitchen {
namespace {

TEST(Tasks, EveryIdHasOneRowWithDistinctSlugGoalAndScript) {
  std::set<std::string> slugs;
  for (int t = 0; t < kNumTasks; ++t) {
    const TaskDef& def = task_def(static_cast<TaskId>(t));
    EXPECT_EQ(static_cast<int>(def.id), t);
    EXPECT_TRUE(slugs.insert(def.slug).second) << def.slug;
    EXPECT_STREQ(task_slug(def.id), def.slug);
    EXPECT_GT(std::strlen(def.goal), 0u) << def.slug;
    EXPECT_GT(def.objects.count, 0) << def.slug;
    EXPECT_LE(def.objects.count, kMaxTaskObjects);
    ASSERT_GT(def.script.count, 0) << def.slug;
    ASSERT_LE(def.script.count, kMaxScriptSteps);
    // every stage but the last interaction names the stage it would fail at
    int last_act = -1;
    for (int k = 0; k < def.script.count; ++k)
      if (!def.script.steps[k].wait) last_act = k;
    ASSERT_GE(last_act, 0) << def.slug;
    for (int k = 0; k < last_act; ++k) {
      if (!def.script.steps[k].wait) {
        EXPECT_NE(def.script.steps[k].required, nullptr) << def.slug;
      }
    }
    EXPECT_NE(def.success, nullptr) << def.slug;
  }
  EXPECT_EQ(static_cast<int>(slugs.size()), kNumTasks);
  EXPECT_STREQ(task_slug(static_cast<TaskId>(kNumTasks)), "?");
  EXPECT_THROW(task_def(static_cast<TaskId>(kNumTasks)), std::out_of_range);
}

// The fresh kitchen of a task satisfies no task predicate that needs work, and the
// interactable fixtures are exactly those every task has plus the row's own.
TEST(Tasks, RowFixturesAreTheInteractableOnes) {
  for (int t = 0; t < kNumTasks; ++t) {
    const TaskDef& def = task_def(static_cast<TaskId>(t));
    const Model m = build_model(def.id, {});
    Data d;
    reset_at_spawn(m, d, 1, 0);
    EXPECT_FALSE(task_success(m, d)) << def.slug;
    for (int k = 0; k < def.fixtures.count; ++k) {
      bool found = false;
      for (int i = 0; i < m.num_objects; ++i)
        found |= m.objects[i].type == def.fixtures.types[k] && m.objects[i].interactable;
      EXPECT_TRUE(found) << def.slug << ": fixture " << type_name(def.fixtures.types[k]);
    }
    for (int i = 0; i < m.num_objects; ++i) {
      if (m.objects[i].type != ObjectType::CounterTop) continue;
      bool listed = false;
      for (int k = 0; k < def.fixtures.count; ++k)
        listed |= def.fixtures.types[k] == ObjectType::CounterTop;
      EXPECT_EQ(m.objects[i].interactable, listed) << def.slug;
    }
  }
}

// solve() runs the row's script: a stage that cannot succeed is reported by its name.
TEST(Tasks, SolverReportsTheFailingStageOfTheRowsScript) {
  const Model m = build_model(TaskId::FillCup, {});
  Data d;
  reset_at_spawn(m, d, 1, 40);
  for (int i = 0; i < m.num_objects; ++i)
    if (d.type[i] == ObjectType::Cup) d.active[i] = 0;  // no cup to pick up
  const SolveResult r = solve(m, d);
  EXPECT_FALSE(r.success);
  EXPECT_STREQ(r.failure, task_def(TaskId::FillCup).script.steps[0].required);
}

}  // namespace
}  // namespace kitchen
