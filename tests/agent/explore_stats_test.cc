// agent/explore_stats.h: the stages come from the task's script, a stage's interaction
// counts as possible only when it would succeed, stages done out of order are told apart,
// and measuring never changes the world nor allocates.
#include "agent/explore_stats.h"

#include <gtest/gtest.h>

#include "arena/alloc_counter.h"
#include "engine/collision.h"
#include "kitchen/step.h"
#include "kitchen/teleport.h"

namespace {

using kitchen::ActionType;
using kitchen::ObjectType;

int first_of(const kitchen::Model& m, ObjectType t) {
  for (int i = 0; i < m.num_objects; ++i)
    if (m.objects[i].type == t && m.objects[i].initially_active) return i;
  return -1;
}

// Frame, then the interaction on object id (which must be listed), as bench explore does.
kitchen::StepResult act(agent::ExploreStats& s, const kitchen::Model& m, kitchen::Data& d,
                        ActionType a, int id) {
  agent::explore_frame(s, m, d);
  const int slot = kitchen::visible_slot(d, id);
  EXPECT_GE(slot, 0);
  const kitchen::Action action = kitchen::make_action(a, slot);
  const kitchen::StepResult r = kitchen::step(m, d, action);
  agent::explore_action(s, m, d, action, id, r);
  return r;
}

TEST(ExploreStats, StagesAreTheScriptsInteractions) {
  agent::ExploreStats s;
  kitchen::Model m = kitchen::build_model(kitchen::TaskId::SliceBread, {});
  agent::explore_stats_init(s, m);
  ASSERT_EQ(s.num_stages, 2);
  EXPECT_EQ(s.stages[0].action, ActionType::Pickup);
  EXPECT_EQ(s.stages[0].type, ObjectType::Knife);
  EXPECT_EQ(s.stages[1].action, ActionType::Slice);
  // cook-potato: pickup, put in pot, knob on; the wait for heat is not a stage
  m = kitchen::build_model(kitchen::TaskId::CookPotato, {});
  agent::explore_stats_init(s, m);
  ASSERT_EQ(s.num_stages, 3);
  kitchen::Data d;
  kitchen::reset_at_spawn(m, d, 1, 40);
  const int knob0 = first_of(m, ObjectType::StoveKnob);  // the pot starts on burner 0
  EXPECT_TRUE(agent::stage_target(m, d, s.stages[2], knob0));
  EXPECT_FALSE(agent::stage_target(m, d, s.stages[2], knob0 + 1));
  EXPECT_TRUE(agent::stage_target(m, d, s.stages[1], m.pot));
  EXPECT_FALSE(agent::stage_target(m, d, s.stages[1], m.plate));
}

TEST(ExploreStats, SliceBreadInOrderCountsEveryStageAndNeverChangesTheWorld) {
  engine::warm_up_collision();
  const kitchen::Model m = kitchen::build_model(kitchen::TaskId::SliceBread, {});
  const int knife = first_of(m, ObjectType::Knife), bread = first_of(m, ObjectType::Bread);
  agent::ExploreStats s;
  agent::explore_stats_init(s, m);
  kitchen::Data d;
  kitchen::reset_at_spawn(m, d, 1, 40);

  // next to the knife: picking it up is possible, slicing is not (empty hand)
  ASSERT_TRUE(kitchen::teleport_to(m, d, knife));
  const std::uint64_t before = kitchen::hash(d);
  {
    arena::AllocGuard guard;
    agent::explore_frame(s, m, d);
    EXPECT_EQ(guard.allocations(), 0u);
  }
  EXPECT_EQ(kitchen::hash(d), before);
  EXPECT_EQ(s.stages[0].frames_legal, 1);
  EXPECT_EQ(s.stages[0].frames_reachable, 1);
  EXPECT_EQ(s.stages[0].frames_reachable_listed, 1);
  EXPECT_EQ(s.stages[0].frames_reachable_box, 1);
  EXPECT_EQ(s.stages[1].frames_legal, 0);

  ASSERT_TRUE(act(s, m, d, ActionType::Pickup, knife).action_ok);
  EXPECT_EQ(s.stages[0].done, 1);
  ASSERT_TRUE(kitchen::teleport_to(m, d, bread));
  const kitchen::StepResult r = act(s, m, d, ActionType::Slice, bread);
  ASSERT_TRUE(r.success);
  EXPECT_EQ(s.stages[1].frames_legal, 1);
  agent::explore_episode_end(s, true);
  EXPECT_EQ(s.successes, 1);
  EXPECT_EQ(s.stages[0].episodes_done_in_order, 1);
  EXPECT_EQ(s.stages[1].episodes_done_in_order, 1);
  EXPECT_EQ(s.stages[1].episodes_legal, 1);
  EXPECT_EQ(s.ok[static_cast<int>(ActionType::Slice)], 1);
  EXPECT_EQ(s.frames, 3);
  EXPECT_GT(s.visible_sum, 0);
  EXPECT_EQ(s.actions_sum, 3 * 8 + 8 * s.visible_sum);
}

TEST(ExploreStats, AFailedOrOutOfOrderInteractionIsNotInOrder) {
  engine::warm_up_collision();
  const kitchen::Model m = kitchen::build_model(kitchen::TaskId::FillCup, {});
  const int cup = first_of(m, ObjectType::Cup);
  agent::ExploreStats s;
  agent::explore_stats_init(s, m);
  ASSERT_EQ(s.num_stages, 3);  // pickup cup, put in sink, fill cup
  kitchen::Data d;
  kitchen::reset_at_spawn(m, d, 1, 40);
  // filling the cup on the counter fails (not in the sink): neither possible nor done
  ASSERT_TRUE(kitchen::teleport_to(m, d, cup));
  EXPECT_FALSE(act(s, m, d, ActionType::Fill, cup).action_ok);
  EXPECT_EQ(s.stages[2].frames_legal, 0);
  EXPECT_EQ(s.stages[2].done, 0);
  // pick it up: stage 0 done (in order), the later stages not
  ASSERT_TRUE(act(s, m, d, ActionType::Pickup, cup).action_ok);
  agent::explore_episode_end(s, false);
  EXPECT_EQ(s.stages[0].episodes_done_in_order, 1);
  EXPECT_EQ(s.stages[1].episodes_done, 0);
  EXPECT_EQ(s.stages[2].episodes_done_in_order, 0);
  EXPECT_EQ(s.successes, 0);
  // a new episode starts with clean flags
  agent::explore_episode_end(s, false);
  EXPECT_EQ(s.episodes, 2);
  EXPECT_EQ(s.stages[0].episodes_done, 1);
  const engine::Json j = agent::explore_stats_json(s);
  EXPECT_EQ(j["stages"].size(), 3u);
  EXPECT_EQ(j["stages"][0]["stage"], "Pickup Cup");
  EXPECT_EQ(j["stages"][0]["episodes_done"], 0.5);
  EXPECT_EQ(j["interactions"]["Fill"]["attempts"], 1);
  EXPECT_EQ(j["interactions"]["Fill"]["ok"], 0);
}

}  // namespace
