// kitchen/teleport: viewpoints of every interactable object, determinism, the held object.
#include "kitchen/teleport.h"

#include <gtest/gtest.h>

#include "kitchen/rules.h"
#include "kitchen/step.h"
#include "kitchen/visibility.h"

namespace kitchen {
namespace {

TEST(Teleport, ReachesEveryInteractableObjectOfEveryTask) {
  int reached = 0, tried = 0;
  for (int t = 0; t < kNumTasks; ++t) {
    const Model m = build_model(static_cast<TaskId>(t), KitchenConfig{});
    Data d;
    reset_at_spawn(m, d, 1, 0);
    for (int id = 0; id < m.num_objects; ++id) {
      if (!m.objects[id].interactable || !d.active[id] || inside_closed(m, d, id)) continue;
      Data e = d;
      ++tried;
      if (!teleport_to(m, e, id)) {
        ADD_FAILURE() << task_slug(static_cast<TaskId>(t)) << ": no viewpoint of object " << id
                      << " (" << type_name(m.objects[id].type) << ")";
        continue;
      }
      ++reached;
      EXPECT_GE(visible_slot(e, id), 0);
      EXPECT_LE(eye_distance(m, e, id), kMaxInteractDist);
      EXPECT_TRUE(m.walkable[cell_index(e.agent_ix, e.agent_iz)]);
      EXPECT_EQ(e.step_count, d.step_count);  // teleporting is not a step
      // and an interaction from there is not TooFar
      Data f = e;
      const StepResult r = step(m, f, make_action(ActionType::Pickup, visible_slot(e, id)));
      EXPECT_NE(r.failure, Failure::TooFar);
      EXPECT_NE(r.failure, Failure::BadTarget);
    }
  }
  EXPECT_GT(tried, 50);
  EXPECT_EQ(reached, tried);
}

TEST(Teleport, DeterministicAndCarriesTheHeldObject) {
  const Model m = build_model(TaskId::CookPotato, KitchenConfig{});
  Data d;
  reset_at_spawn(m, d, 3, 10);
  int potato = -1, fridge = -1;
  for (int id = 0; id < m.num_objects; ++id) {
    if (m.objects[id].type == ObjectType::Potato && m.objects[id].interactable) potato = id;
    if (m.objects[id].type == ObjectType::Fridge && m.objects[id].interactable) fridge = id;
  }
  ASSERT_GE(potato, 0);
  ASSERT_GE(fridge, 0);
  Data a = d, b = d;
  ASSERT_TRUE(teleport_to(m, a, potato));
  ASSERT_TRUE(teleport_to(m, b, potato));
  EXPECT_EQ(hash(a), hash(b));
  ASSERT_TRUE(step(m, a, make_action(ActionType::Pickup, visible_slot(a, potato))).action_ok);
  ASSERT_EQ(a.held_id, potato);
  ASSERT_TRUE(teleport_to(m, a, fridge));
  const engine::Vec3 hand = hand_position(m, a);
  EXPECT_NEAR(a.pose[potato].p.x, hand.x, 1e-5f);
  EXPECT_NEAR(a.pose[potato].p.y, hand.y, 1e-5f);
  EXPECT_NEAR(a.pose[potato].p.z, hand.z, 1e-5f);
  // the held object itself is never a target
  Data c = a;
  EXPECT_FALSE(teleport_to(m, c, potato));
  EXPECT_EQ(hash(c), hash(a));
  EXPECT_FALSE(teleport_to(m, c, -1));
  EXPECT_FALSE(teleport_to(m, c, m.num_objects));
}

}  // namespace
}  // namespace kitchen
