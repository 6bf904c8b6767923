// kitchen/step: navigation, rewards, truncation, bad input, reach, and zero heap
// allocations per step after warm-up on every task.
#include "kitchen/step.h"

#include <gtest/gtest.h>

#include "arena/alloc_counter.h"
#include "arena/heap_redirect.h"
#include "engine/collision.h"
#include "kitchen/scenarios.h"
#include "kitchen/visibility.h"
#include "kitchen_test_util.h"

namespace kitchen {
namespace {

using namespace kitchen::testing;
using T = ObjectType;

TEST(Navigation, MovesOneCellPerStepInTheFacedDirection) {
  const Model m = build_model(TaskId::SliceBread, {});
  Data d;
  reset_at_spawn(m, d, 1, 40);  // the centre cell (0, 0)
  EXPECT_EQ(d.agent_ix, kGridHalf);
  EXPECT_EQ(d.agent_iz, kGridHalf);
  EXPECT_EQ(d.agent_yaw, 0);
  EXPECT_EQ(d.agent_pitch, kPitchZeroIndex);
  EXPECT_TRUE(step(m, d, make_action(ActionType::MoveAhead)).action_ok);
  EXPECT_EQ(d.agent_iz, kGridHalf + 1);  // North is +z
  EXPECT_TRUE(step(m, d, make_action(ActionType::MoveRight)).action_ok);
  EXPECT_EQ(d.agent_ix, kGridHalf + 1);  // facing North, right is +x (East)
  EXPECT_TRUE(step(m, d, make_action(ActionType::RotateRight)).action_ok);
  EXPECT_EQ(d.agent_yaw, 1);
  EXPECT_TRUE(step(m, d, make_action(ActionType::MoveBack)).action_ok);
  EXPECT_EQ(d.agent_ix, kGridHalf);
  EXPECT_TRUE(step(m, d, make_action(ActionType::MoveLeft)).action_ok);
  EXPECT_EQ(d.agent_iz, kGridHalf + 2);
  EXPECT_TRUE(step(m, d, make_action(ActionType::RotateLeft)).action_ok);
  EXPECT_TRUE(step(m, d, make_action(ActionType::RotateLeft)).action_ok);
  EXPECT_EQ(d.agent_yaw, 3);
}

TEST(Navigation, FurnitureBlocksAndPitchIsClamped) {
  const Model m = build_model(TaskId::SliceBread, {});
  Data d;
  reset_at_spawn(m, d, 1, 40);
  int moved = 0;
  StepResult r{};
  for (int k = 0; k < 10; ++k) {
    r = step(m, d, make_action(ActionType::MoveAhead));
    moved += r.action_ok;
  }
  EXPECT_EQ(moved, 6);  // z = 0 .. 1.5; the counter front is at z = 1.9 and the body radius 0.2
  EXPECT_EQ(r.failure, Failure::Blocked);
  for (int k = 0; k < 2; ++k) EXPECT_TRUE(step(m, d, make_action(ActionType::LookDown)).action_ok);
  EXPECT_EQ(step(m, d, make_action(ActionType::LookDown)).failure, Failure::PitchLimit);
  EXPECT_EQ(d.agent_pitch, 4);  // +60 degrees = looking down
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(step(m, d, make_action(ActionType::LookUp)).action_ok);
  EXPECT_EQ(step(m, d, make_action(ActionType::LookUp)).failure, Failure::PitchLimit);
  EXPECT_EQ(d.agent_pitch, 0);
}

TEST(Step, BadInputIsAFailedActionLikeAnyOther) {
  // a bad action must leave the world exactly as a step that does nothing (LookUp at the
  // pitch limit): only time passes (the clock and the rules over time)
  const Model m = build_model(TaskId::MakeSalad, {});
  Data d;
  reset_at_spawn(m, d, 1, 40);
  d.agent_pitch = 0;
  refresh_visible_geometric(m, d);
  Data e = d, f = d;
  StepResult r = step(m, d, Action{200, 0});
  EXPECT_FALSE(r.action_ok);
  EXPECT_EQ(r.failure, Failure::BadActionType);
  r = step(m, f, Action{static_cast<std::uint8_t>(ActionType::Pickup), 250});
  EXPECT_EQ(r.failure, Failure::BadTarget);
  EXPECT_EQ(step(m, e, make_action(ActionType::LookUp)).failure, Failure::PitchLimit);
  d.last_failure = f.last_failure = e.last_failure;
  char buf[64];
  EXPECT_STREQ(first_difference(e, d, buf, sizeof buf), "");
  EXPECT_STREQ(first_difference(e, f, buf, sizeof buf), "");
}

TEST(Step, ObjectsBeyondReachAreTooFar) {
  const Model m = build_model(TaskId::SliceBread, {});
  Data d;
  reset_at_spawn(m, d, 1, 40);  // centre of the room: the north counters are ~2 m away
  int far = -1;
  for (int k = 0; k < static_cast<int>(d.visible.size()); ++k)
    if (eye_distance(m, d, d.visible[k]) > kMaxInteractDist) far = k;
  ASSERT_GE(far, 0);
  EXPECT_EQ(step(m, d, make_action(ActionType::Open, far)).failure, Failure::TooFar);
}

TEST(Step, PickupNeedsAPickupableTarget) {
  const Model m = build_model(TaskId::SliceBread, {});
  Data d;
  reset_at_spawn(m, d, 1, 40);
  EXPECT_EQ(act(m, d, ActionType::Pickup, m.dining_table).failure, Failure::NotPickupable);
  EXPECT_EQ(act(m, d, ActionType::Open, m.dining_table).failure, Failure::NotOpenable);
  EXPECT_EQ(act(m, d, ActionType::ToggleOn, m.dining_table).failure, Failure::NotToggleable);
  const int knife = find_type(m, d, T::Knife);
  ASSERT_TRUE(act(m, d, ActionType::Pickup, knife).action_ok);
  EXPECT_TRUE(d.held[knife]);
  EXPECT_EQ(d.parent[knife], kNone);
  // the held object rides at the hand
  const engine::Vec3 h = hand_position(m, d), p = d.pose[knife].p;
  EXPECT_NEAR(h.x, p.x, 1e-6f);
  EXPECT_NEAR(h.y, p.y, 1e-6f);
  EXPECT_NEAR(h.z, p.z, 1e-6f);
}

TEST(Step, PenaltyEveryStepAndTruncationAt500) {
  const Model m = build_model(TaskId::SliceBread, {});
  Data d;
  reset_at_spawn(m, d, 1, 40);
  StepResult r{};
  for (int k = 1; k <= 500; ++k) {
    r = wait(m, d);
    ASSERT_FLOAT_EQ(r.reward, -0.04f);
    ASSERT_EQ(r.done, k == 500) << k;
  }
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.success);
  r = wait(m, d);
  EXPECT_EQ(r.failure, Failure::EpisodeOver);
  EXPECT_EQ(d.step_count, 500u);
  EXPECT_FLOAT_EQ(r.reward, 0.0f);
}

// Fills the cup of fill-cup (its task predicate) from spawn 40; returns the Fill step.
StepResult fill_the_cup(const Model& m, Data& d, int* cup) {
  reset_at_spawn(m, d, 1, 40);
  *cup = find_type(m, d, T::Cup);
  EXPECT_TRUE(act(m, d, ActionType::Pickup, *cup).action_ok);
  EXPECT_TRUE(act(m, d, ActionType::Put, m.sink_basin).action_ok);
  return act(m, d, ActionType::Fill, *cup);
}

// KitchenConfig::end_on_success = false: success is reported and rewarded once, the state
// persists and can be acted on, and only the time limit ends the episode.
TEST(Step, WithoutEndOnSuccessTheEpisodeRunsToTheTimeLimit) {
  KitchenConfig cfg;
  cfg.end_on_success = false;
  cfg.max_steps = 120;
  const Model m = build_model(TaskId::FillCup, cfg);
  Data d;
  int cup = -1;
  const StepResult r = fill_the_cup(m, d, &cup);
  ASSERT_TRUE(r.action_ok);
  EXPECT_TRUE(r.success);
  EXPECT_FALSE(r.done);
  EXPECT_FALSE(r.truncated);
  EXPECT_FLOAT_EQ(r.reward, 1.0f - 0.04f);
  EXPECT_TRUE(d.success);
  EXPECT_FALSE(d.done);
  const int success_step = static_cast<int>(d.step_count);
  ASSERT_LT(success_step, cfg.max_steps - 10);

  // the next step is an ordinary step: no second success, no second reward
  StepResult w = wait(m, d);
  EXPECT_TRUE(w.action_ok);
  EXPECT_EQ(w.failure, Failure::None);
  EXPECT_FALSE(w.success);
  EXPECT_FALSE(w.done);
  EXPECT_FLOAT_EQ(w.reward, -0.04f);
  EXPECT_TRUE(d.filled[cup]);
  EXPECT_TRUE(d.success);  // the episode's verdict is kept

  // the filled cup can be taken out of the sink and stays filled
  const StepResult p = act(m, d, ActionType::Pickup, cup);
  EXPECT_TRUE(p.action_ok);
  EXPECT_FALSE(p.success);
  EXPECT_TRUE(d.held[cup]);
  EXPECT_TRUE(d.filled[cup]);

  while (static_cast<int>(d.step_count) < cfg.max_steps - 1) {
    w = wait(m, d);
    ASSERT_FALSE(w.done) << d.step_count;
    ASSERT_FALSE(w.success) << d.step_count;
  }
  w = wait(m, d);
  EXPECT_TRUE(w.done);
  EXPECT_TRUE(w.truncated);
  EXPECT_FALSE(w.success);
  EXPECT_TRUE(d.done);
  EXPECT_TRUE(d.filled[cup]);
  EXPECT_EQ(static_cast<int>(d.step_count), cfg.max_steps);
  w = wait(m, d);
  EXPECT_EQ(w.failure, Failure::EpisodeOver);
  EXPECT_TRUE(w.success);  // after the end, steps report the episode's verdict
}

// The default (end_on_success = true, the paper) ends the episode on the success step, and
// up to that step both settings give the same state apart from the done flag.
TEST(Step, EndOnSuccessEndsTheEpisodeOnTheSuccessStep) {
  const Model on = build_model(TaskId::FillCup, {});
  KitchenConfig cfg;
  cfg.end_on_success = false;
  const Model off = build_model(TaskId::FillCup, cfg);
  Data a, b;
  int cup_a = -1, cup_b = -1;
  const StepResult ra = fill_the_cup(on, a, &cup_a), rb = fill_the_cup(off, b, &cup_b);
  EXPECT_TRUE(ra.success);
  EXPECT_TRUE(ra.done);
  EXPECT_FALSE(ra.truncated);
  EXPECT_FLOAT_EQ(ra.reward, rb.reward);
  EXPECT_EQ(a.step_count, b.step_count);
  EXPECT_TRUE(a.done);
  EXPECT_FALSE(b.done);
  b.done = 1;
  EXPECT_EQ(hash(a), hash(b));
  EXPECT_EQ(wait(on, a).failure, Failure::EpisodeOver);
}

TEST(Step, ResetDrawsTheSpawnFromTheSeededRng) {
  const Model m = build_model(TaskId::SliceBread, {});
  Data a, b;
  int distinct = 0, last = -1;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    reset(m, a, seed);
    reset_at_spawn(m, b, seed, a.spawn);
    ASSERT_EQ(hash(a), hash(b)) << seed;
    distinct += a.spawn != last;
    last = a.spawn;
  }
  EXPECT_GT(distinct, 30);
  EXPECT_THROW(reset_at_spawn(m, b, 1, 81), std::out_of_range);
}

TEST(Step, ZeroHeapAllocationsPerStepAfterWarmUpOnEveryTask) {
  engine::warm_up_collision();
  for (int t = 0; t < kNumTasks; ++t) {
    const Model m = build_model(static_cast<TaskId>(t), {});
    static Data d;
    // half the steps are reachable interactions, so Put placement (FCL) runs often
    RandomPolicy pol = RandomPolicy::from_seed(static_cast<std::uint64_t>(t) + 11, 0.5f);
    reset(m, d, pol.next_episode_seed());
    for (int k = 0; k < 2000; ++k) random_step(m, d, pol);
    RandomStepStats stats;
    const std::size_t redirected0 = arena::redirected_allocations();
    arena::AllocGuard guard;
    for (int k = 0; k < 5000; ++k) random_step(m, d, pol, &stats);
    EXPECT_EQ(guard.allocations(), 0u) << task_slug(m.task);
    // FCL's narrow phase did run (placement and settling), from the redirect arena only
    EXPECT_GT(arena::redirected_allocations(), redirected0) << task_slug(m.task);
    EXPECT_EQ(stats.steps, 5000u);
    EXPECT_GT(stats.episodes, 0u);
  }
}

TEST(Step, ZeroHeapAllocationsInScriptedEpisodesWithPlacement) {
  engine::warm_up_collision();
  // cook-potato: putting the potato into the pot runs FCL against the pot's walls
  const Model m = build_model(TaskId::CookPotato, {});
  static Data d;
  reset_at_spawn(m, d, 1, 0);
  solve(m, d);  // warm-up (the solver's own scratch is static)
  reset_at_spawn(m, d, 1, 5);
  arena::AllocGuard guard;
  const SolveResult r = solve(m, d);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_TRUE(r.success);
}

}  // namespace
}  // namespace kitchen

namespace kitchen {
namespace {

TEST(Step, RenderedModeLeavesTheVisibleListToTheRenderer) {
  KitchenConfig cfg;
  cfg.visibility = Visibility::Rendered;
  const Model m = build_model(TaskId::SliceBread, cfg);
  Data d;
  reset_at_spawn(m, d, 1, 40);
  EXPECT_TRUE(d.visible.empty());  // nothing until observe() writes it
  const int knife = testing::find_type(m, d, ObjectType::Knife);
  d.visible.push_back(static_cast<std::uint16_t>(knife));  // as observe() would
  step(m, d, make_action(ActionType::MoveAhead));
  ASSERT_EQ(d.visible.size(), 1u);
  EXPECT_EQ(d.visible[0], knife);
  // the reach rule still holds in Rendered mode: the knife is ~2 m away
  EXPECT_EQ(step(m, d, make_action(ActionType::Pickup, 0)).failure, Failure::TooFar);
}

}  // namespace
}  // namespace kitchen
