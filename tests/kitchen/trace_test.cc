// kitchen/trace.h: scripted and random recordings replay, episodes restart inside a trace,
// and the deltas rebuild every recorded state (files and the loader: trace_file_test.cc).
#include "kitchen/trace.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "arena/alloc_counter.h"
#include "engine/hash.h"
#include "kitchen/replay.h"
#include "kitchen/scenarios.h"
#include "kitchen/solver.h"
#include "kitchen/step.h"
#include "kitchen/trace_file.h"

namespace kitchen {
namespace {

// `loadkit record --policy scripted`: the solver's hook records every step it takes; the
// trace replays with 0 divergences and ends in the task's success, and recording does not
// change what the solver does (same steps and final state as solve() without a hook).
TEST(Trace, ScriptedPolicyEveryTaskReplaysToSuccess) {
  for (int ti = 0; ti < kNumTasks; ++ti) {
    const TaskId task = static_cast<TaskId>(ti);
    const std::uint64_t seed = 3 + ti;
    SolveResult solved{};
    const Trace t = record_scripted(trace_header(task, {}, seed), 500, &solved);
    ASSERT_TRUE(solved.success) << task_slug(task) << ": " << solved.failure;
    EXPECT_EQ(t.header.policy, TracePolicy::Scripted);
    ASSERT_EQ(static_cast<int>(t.steps.size()), solved.steps) << task_slug(task);
    const std::vector<std::uint8_t> bytes = serialize_trace(t);  // what save_trace writes
    Trace u;
    std::string err;
    ASSERT_TRUE(parse_trace(bytes.data(), bytes.size(), &u, &err)) << err;
    bool ended_in_success = false;
    ReplayOptions opt;
    opt.ctx = &ended_in_success;
    opt.after_step = [](void* ctx, int, TraceSim& sim) {
      *static_cast<bool*>(ctx) = sim.d.success != 0;
    };
    const ReplayResult r = replay_trace(u, opt);
    EXPECT_FALSE(r.diverged) << task_slug(task) << "\n" << r.report;
    EXPECT_EQ(r.steps, solved.steps);
    EXPECT_TRUE(ended_in_success) << task_slug(task);

    const Model m = build_model(task, {});
    Data d;
    reset(m, d, seed);
    const SolveResult plain = solve(m, d);
    EXPECT_EQ(plain.steps, solved.steps) << task_slug(task);
    EXPECT_EQ(hash(d), t.steps.back().data_hash) << task_slug(task);
  }
}

// In Rendered visibility the hook's observe() rewrites d.visible, and the solver plans on
// it; the replay re-executes the same observe, so it still matches step for step.
TEST(Trace, ScriptedPolicyRenderedVisibilityReplays) {
  KitchenConfig cfg;
  cfg.visibility = Visibility::Rendered;
  SolveResult solved{};
  const Trace t = record_scripted(trace_header(TaskId::FillCup, cfg, 1), 500, &solved);
  EXPECT_TRUE(solved.success) << solved.failure;  // seed 1 succeeds (seed 2 does not)
  ASSERT_GT(t.steps.size(), 10u);
  const ReplayResult r = replay_trace(t, {});
  EXPECT_FALSE(r.diverged) << r.report;
  EXPECT_EQ(r.steps, static_cast<int>(t.steps.size()));
}

// --steps caps a scripted trace: the first N of the solver's steps, replayable.
TEST(Trace, ScriptedPolicyCapKeepsTheFirstSteps) {
  const TraceHeader h = trace_header(TaskId::CookPotato, {}, 4);
  const Trace whole = record_scripted(h, 500), capped = record_scripted(h, 10);
  ASSERT_GT(whole.steps.size(), 10u);
  ASSERT_EQ(capped.steps.size(), 10u);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(capped.steps[k].data_hash, whole.steps[k].data_hash);
  EXPECT_FALSE(replay_trace(capped, {}).diverged);
}

TEST(Trace, StepsChangeTheStateAndObservationHashes) {
  const Trace t = record_random(trace_header(TaskId::MakeSalad, {}, 5), 60);
  int data_changes = 0, obs_changes = 0;
  for (std::size_t k = 1; k < t.steps.size(); ++k) {
    data_changes += t.steps[k].data_hash != t.steps[k - 1].data_hash;
    obs_changes += t.steps[k].obs_hash != t.steps[k - 1].obs_hash;
  }
  // step_count alone changes Data every step; navigation changes the view often
  EXPECT_EQ(data_changes, 59);
  EXPECT_GT(obs_changes, 5);
  EXPECT_NE(t.steps[0].obs_hash, 0u);
}

TEST(Trace, MultiEpisodeTraceResetsInside) {
  KitchenConfig cfg;
  cfg.max_steps = 20;  // short episodes: the trace must restart them
  const Trace t = record_random(trace_header(TaskId::FillCup, cfg, 3), 70);
  int resets = 0;
  for (const TraceStep& s : t.steps) resets += (s.flags & kStepReset) != 0;
  EXPECT_GE(resets, 3);
  EXPECT_FALSE(replay_trace(t, {}).diverged);
}

TEST(Trace, DeltasRebuildEveryRecordedState) {
  const Trace t = record_random(trace_header(TaskId::CookPotato, {}, 4), 50);
  Data ref;
  clear(ref);
  for (std::size_t k = 0; k <= t.steps.size(); ++k) {
    ASSERT_TRUE(apply_delta(t, k, ref));
    EXPECT_EQ(hash(ref), k == 0 ? t.initial_data_hash : t.steps[k - 1].data_hash);
  }
  // compact: far less than a full Data per step
  EXPECT_LT(t.deltas.size(), sizeof(Data) + 50 * sizeof(Data) / 8);
}

}  // namespace
}  // namespace kitchen
