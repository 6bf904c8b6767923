// kitchen/solver: every task is solved from every one of the 81 spawns within 500 steps.
#include "kitchen/solver.h"

#include <gtest/gtest.h>

#include "kitchen/step.h"

namespace kitchen {
namespace {

TEST(Solver, SolvesAllTasksFromAllSpawns) {
  int solved = 0;
  for (int t = 0; t < kNumTasks; ++t) {
    const Model m = build_model(static_cast<TaskId>(t), {});
    Data d;
    for (int s = 0; s < kNumSpawns; ++s) {
      reset_at_spawn(m, d, 1, s);
      const SolveResult r = solve(m, d);
      EXPECT_TRUE(r.success) << task_slug(m.task) << " spawn " << s << ": " << r.failure;
      EXPECT_LE(r.steps, 500);
      EXPECT_TRUE(d.done);
      solved += r.success;
    }
  }
  EXPECT_EQ(solved, kNumTasks * kNumSpawns);
}

TEST(Solver, SolvedEpisodesAreReproducible) {
  const Model m = build_model(TaskId::ApplePlateTable, {});
  Data a, b;
  reset_at_spawn(m, a, 5, 17);
  reset_at_spawn(m, b, 5, 17);
  solve(m, a);
  solve(m, b);
  EXPECT_EQ(hash(a), hash(b));
}

}  // namespace
}  // namespace kitchen
