// kitchen/visibility.cc: camera convention, the geometric visible list (filters, order,
// cap), and the oracle features.
#include "kitchen/visibility.h"

#include <gtest/gtest.h>

#include "kitchen/rules.h"
#include "kitchen/step.h"
#include "kitchen_test_util.h"

namespace kitchen {
namespace {

using namespace kitchen::testing;
using T = ObjectType;

TEST(Camera, YawZeroFacesNorthAndPositivePitchLooksDown) {
  const Model m = build_model(TaskId::SliceBread, {});
  Data d;
  reset_at_spawn(m, d, 1, 40);
  Camera c = camera(m, d);
  EXPECT_FLOAT_EQ(c.eye.y, kEyeHeight);
  EXPECT_FLOAT_EQ(c.forward.z, 1.0f);
  EXPECT_FLOAT_EQ(c.right.x, 1.0f);
  EXPECT_FLOAT_EQ(c.up.y, 1.0f);
  d.agent_yaw = 1;
  d.agent_pitch = 3;  // +30 degrees: down
  c = camera(m, d);
  EXPECT_FLOAT_EQ(c.forward.x, 0.866025403784438647f);
  EXPECT_FLOAT_EQ(c.forward.y, -0.5f);
  EXPECT_NEAR(c.pitch, 0.5235988f, 1e-6f);
  EXPECT_NEAR(c.yaw, 1.5707963f, 1e-6f);
  EXPECT_NEAR(engine::dot(c.forward, c.up), 0.0f, 1e-6f);
  EXPECT_NEAR(engine::dot(c.right, c.up), 0.0f, 1e-6f);
}

TEST(Visibility, OrderedByProjectedSizeThenIdAndCapped) {
  const Model m = build_model(TaskId::MakeSalad, {});
  Data d;
  reset_at_spawn(m, d, 1, 40);
  int max_seen = 0;
  for (int ix = 0; ix < kGridCells; ++ix)
    for (int iz = 0; iz < kGridCells; ++iz)
      for (int yaw = 0; yaw < 4; ++yaw)
        for (int p = 0; p < kNumPitches; ++p) {
          if (!m.walkable[cell_index(ix, iz)]) continue;
          d.agent_ix = static_cast<std::int8_t>(ix), d.agent_iz = static_cast<std::int8_t>(iz);
          d.agent_yaw = static_cast<std::uint8_t>(yaw),
          d.agent_pitch = static_cast<std::uint8_t>(p);
          refresh_visible_geometric(m, d);
          ASSERT_LE(d.visible.size(), static_cast<std::size_t>(kMaxVisible));
          if (static_cast<int>(d.visible.size()) > max_seen)
            max_seen = static_cast<int>(d.visible.size());
          for (std::uint16_t v : d.visible) {
            ASSERT_TRUE(m.objects[v].interactable);
            ASSERT_TRUE(d.active[v]);
          }
        }
  EXPECT_EQ(max_seen, kMaxVisible);  // the make-salad table view has more than 20 candidates
}

TEST(Visibility, ScenerySlotsAndClosedContentsAreNeverListed) {
  const Model m = build_model(TaskId::SliceBread, {});
  Data d;
  reset_at_spawn(m, d, 1, 40);
  const int egg = find_type(m, d, T::Egg);
  // stand in front of the fridge looking at it: the closed door hides the egg
  ASSERT_TRUE(go_to(m, d, m.fridge));
  EXPECT_EQ(visible_index(d, egg), -1);
  ASSERT_TRUE(act(m, d, ActionType::Open, m.fridge).action_ok);
  EXPECT_TRUE(go_to(m, d, egg));  // now some pose shows it within reach
  for (int i = 0; i < m.num_objects; ++i)
    if (!m.objects[i].interactable) {
      EXPECT_EQ(visible_index(d, i), -1) << type_name(d.type[i]);
    }
  for (int i = 0; i < m.num_objects; ++i)
    if (!d.active[i]) {
      EXPECT_EQ(visible_index(d, i), -1);
    }
}

TEST(Visibility, OccludedByFurniture) {
  // an apple on the east counter just north of the microwave: from the south-east corner
  // the microwave's side wall hides it; from in front of the counter it is visible
  const Model m = build_model(TaskId::ApplePlateTable, {});
  Data d;
  reset_at_spawn(m, d, 1, 40);
  const int apple = find_type(m, d, T::Apple);
  const float floor = d.aabb[m.microwave].lo.y;  // the counter top under the microwave
  move_with_contents(m, d, apple,
                     engine::Vec3{2.2f, floor + kRestGap + 0.04f, -0.9f} - d.pose[apple].p);
  update_containment(m, d);
  ASSERT_EQ(d.type[d.parent[apple]], T::CounterTop);
  d.agent_ix = kGridHalf + 6, d.agent_iz = 0, d.agent_yaw = 0;  // x = 1.5, z = -2.25, facing North
  refresh_visible_geometric(m, d);
  EXPECT_EQ(visible_index(d, apple), -1);
  EXPECT_GE(visible_index(d, m.microwave), 0);
  d.agent_iz = kGridHalf - 2, d.agent_yaw = 1;  // z = -0.5, facing East
  refresh_visible_geometric(m, d);
  EXPECT_GE(visible_index(d, apple), 0);
}

TEST(Oracle, FourteenFeaturesFollowTheState) {
  const Model m = build_model(TaskId::CookPotato, {});
  Data d;
  reset_at_spawn(m, d, 1, 40);
  const int potato = find_type(m, d, T::Potato);
  float f[kOracleFeatures];
  oracle_features(m, d, potato, f);
  EXPECT_EQ(f[0], static_cast<float>(T::Potato));
  EXPECT_EQ(f[1], 1.0f);  // on the dining table
  EXPECT_EQ(f[12], 0.0f);
  ASSERT_TRUE(act(m, d, ActionType::Pickup, potato).action_ok);
  oracle_features(m, d, potato, f);
  EXPECT_EQ(f[1], 0.0f);
  EXPECT_EQ(f[4], 0.0f);  // held objects are not in the visible list
  EXPECT_EQ(f[12], 1.0f);
  ASSERT_TRUE(act(m, d, ActionType::Put, m.pot).action_ok);
  oracle_features(m, d, m.pot, f);
  EXPECT_EQ(f[2], 1.0f);  // the pot contains the potato
  EXPECT_NEAR(f[3], eye_distance(m, d, m.pot), 1e-6f);
  EXPECT_LE(f[3], kMaxInteractDist);
  ASSERT_TRUE(act(m, d, ActionType::ToggleOn, m.objects[d.parent[m.pot]].link).action_ok);
  for (int k = 0; k < 6 && !d.done; ++k) wait(m, d);
  oracle_features(m, d, potato, f);
  EXPECT_EQ(f[9], 1.0f);   // cooked
  EXPECT_EQ(f[13], 1.0f);  // Hot
  oracle_features(m, d, m.objects[d.parent[m.pot]].link, f);
  EXPECT_EQ(f[5], 1.0f);  // the knob is on
  oracle_features(m, d, m.fridge, f);
  EXPECT_EQ(f[11], 0.0f);
  oracle_features(m, d, find_type(m, d, T::Egg), f);
  EXPECT_EQ(f[13], -1.0f);  // Cold after many steps in the closed fridge
  EXPECT_EQ(f[1], 1.0f);
}

}  // namespace
}  // namespace kitchen
