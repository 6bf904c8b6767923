// kitchen/replay.h: replays of recorded traces match; a deliberately perturbed run is caught
// at exactly the perturbed step with exactly the perturbed field; trace diffs find the first
// differing step.
#include "kitchen/replay.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "kitchen/step.h"
#include "kitchen/trace.h"

namespace kitchen {
namespace {

struct Perturb {
  int at_step;
  int object;
  bool hit = false;
};

// Flips the lowest mantissa bit of pose[object].p.x after step at_step.
void flip_pose_bit(void* ctx, int step, TraceSim& sim) {
  auto* p = static_cast<Perturb*>(ctx);
  if (step != p->at_step) return;
  std::uint32_t bits;
  std::memcpy(&bits, &sim.d.pose[p->object].p.x, 4);
  bits ^= 1u;
  std::memcpy(&sim.d.pose[p->object].p.x, &bits, 4);
  p->hit = true;
}

TEST(Replay, PoseBitFlipIsCaughtAtThatStepWithThatField) {
  const Trace t = record_random(trace_header(TaskId::SliceLettuceTomato, {}, 21), 80);
  for (int k : {0, 1, 37, 80}) {
    const int object = 30 + k % 5;  // some small task object
    Perturb p{k, object};
    ReplayOptions opt;
    opt.after_step = flip_pose_bit;
    opt.ctx = &p;
    const ReplayResult r = replay_trace(t, opt);
    ASSERT_TRUE(p.hit);
    ASSERT_TRUE(r.diverged);
    EXPECT_EQ(r.step, k);
    EXPECT_TRUE(r.data_differs);
    EXPECT_EQ(r.num_fields, 1) << r.report;
    EXPECT_EQ(r.first_field, "pose[" + std::to_string(object) + "]");
    // expected and got print as hex floats
    EXPECT_NE(r.report.find("pose[" + std::to_string(object) + "]: expected {p ("),
              std::string::npos)
        << r.report;
    EXPECT_NE(r.report.find("p+0"), std::string::npos) << r.report;
  }
}

void bump_rng(void* ctx, int step, TraceSim& sim) {
  if (step == *static_cast<int*>(ctx)) sim.d.rng.next_u64();
}

TEST(Replay, RngAdvanceIsNamed) {
  const Trace t = record_random(trace_header(TaskId::FillCup, {}, 8), 40);
  int at = 12;
  ReplayOptions opt;
  opt.after_step = bump_rng;
  opt.ctx = &at;
  const ReplayResult r = replay_trace(t, opt);
  ASSERT_TRUE(r.diverged);
  EXPECT_EQ(r.step, 12);
  EXPECT_EQ(r.first_field, "rng");
  EXPECT_EQ(r.num_fields, 1);
}

void scribble_frame(void* ctx, int step, TraceSim& sim) {
  if (step == *static_cast<int*>(ctx)) sim.obs.ego[100] ^= 0xFF;
}

TEST(Replay, ObservationOnlyDivergenceIsReported) {
  const Trace t = record_random(trace_header(TaskId::CookPotato, {}, 3), 30);
  int at = 7;
  ReplayOptions opt;
  opt.after_step = scribble_frame;
  opt.ctx = &at;
  const ReplayResult r = replay_trace(t, opt);
  ASSERT_TRUE(r.diverged);
  EXPECT_EQ(r.step, 7);
  EXPECT_TRUE(r.obs_differs);
  EXPECT_FALSE(r.data_differs);
  EXPECT_EQ(r.num_fields, 0);
}

TEST(Replay, UntilStopsEarly) {
  const Trace t = record_random(trace_header(TaskId::MakeSalad, {}, 1), 50);
  ReplayOptions opt;
  opt.until = 20;
  const ReplayResult r = replay_trace(t, opt);
  EXPECT_FALSE(r.diverged);
  EXPECT_EQ(r.steps, 20);
}

TEST(Replay, TamperedRecordedHashIsADivergence) {
  Trace t = record_random(trace_header(TaskId::SliceBread, {}, 6), 25);
  t.steps[9].obs_hash ^= 1;  // as if the recording binary rendered differently at step 10
  const ReplayResult r = replay_trace(t, {});
  ASSERT_TRUE(r.diverged);
  EXPECT_EQ(r.step, 10);
}

TEST(Diff, IdenticalTracesDoNotDiffer) {
  const Trace a = record_random(trace_header(TaskId::ToastBread, {}, 4), 40);
  const Trace b = record_random(trace_header(TaskId::ToastBread, {}, 4), 40);
  const TraceDiff d = diff_traces(a, b);
  EXPECT_FALSE(d.header_differs) << d.header_report;
  EXPECT_FALSE(d.differs) << d.report;
}

TEST(Diff, FirstDifferingStepAndFields) {
  const Trace a = record_random(trace_header(TaskId::ToastBread, {}, 4), 40);
  // replay a with a perturbation and record what the perturbed run did
  auto sim = make_trace_sim(a.header);
  TraceRecorder rec(a.header);
  sim_reset(*sim, a.header.seed);
  rec.begin(sim->d, &sim->obs);
  for (std::size_t k = 0; k < a.steps.size(); ++k) {
    sim_step(*sim, a.steps[k].action);
    if (k + 1 == 15) sim->d.agent_yaw = static_cast<std::uint8_t>((sim->d.agent_yaw + 1) % 4);
    rec.add(sim->d, &sim->obs, a.steps[k].action, a.steps[k].flags, a.steps[k].reset_seed);
  }
  const TraceDiff d = diff_traces(a, rec.trace());
  ASSERT_TRUE(d.differs);
  EXPECT_EQ(d.step, 15);
  EXPECT_NE(d.report.find("agent_yaw"), std::string::npos) << d.report;

  const Trace c = record_random(trace_header(TaskId::ToastBread, {}, 5), 40);
  const TraceDiff e = diff_traces(a, c);
  EXPECT_TRUE(e.header_differs);
  EXPECT_NE(e.header_report.find("seed"), std::string::npos);
  EXPECT_TRUE(e.differs);
  EXPECT_EQ(e.step, 0);  // other seed: other spawn
}

TEST(Diff, ShorterTraceEnds) {
  const Trace a = record_random(trace_header(TaskId::FillCup, {}, 2), 30);
  const Trace b = record_random(trace_header(TaskId::FillCup, {}, 2), 20);
  const TraceDiff d = diff_traces(a, b);
  ASSERT_TRUE(d.differs);
  EXPECT_EQ(d.step, 21);
}

}  // namespace
}  // namespace kitchen
