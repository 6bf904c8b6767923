// kitchen/state_changes.h: a step's changes named as diff names the fields, in words.
#include "kitchen/state_changes.h"

#include <gtest/gtest.h>

#include <string>

#include "kitchen/step.h"
#include "kitchen_test_util.h"

namespace kitchen {
namespace {

std::string joined(const std::vector<StateChange>& c) {
  std::string s;
  for (const StateChange& x : c) s += x.field + " = " + x.text + "\n";
  return s;
}

TEST(StateChanges, ObjectLabelsNumberInstancesOfAType) {
  const Model m = build_model(TaskId::SliceBread, {});
  int first = -1, second = -1;
  for (int i = 0; i < m.num_objects; ++i)
    if (m.objects[i].type == ObjectType::CounterTop) (first < 0 ? first : second) = i;
  ASSERT_GE(second, 0) << "the kitchen has several counter tops";
  EXPECT_EQ(object_label(m, first), "CounterTop_1");
  EXPECT_NE(object_label(m, second), "CounterTop_1");
  EXPECT_EQ(object_label(m, m.num_objects), "object" + std::to_string(m.num_objects));
}

TEST(StateChanges, EqualStatesAndBookkeepingOnlyChangeNothing) {
  const Model m = build_model(TaskId::SliceBread, {});
  Data a;
  reset(m, a, 5);
  Data b = a;
  EXPECT_TRUE(state_changes(m, a, b).empty());
  b.step_count += 1;
  b.rng.s[0] ^= 1;
  EXPECT_TRUE(state_changes(m, a, b).empty()) << joined(state_changes(m, a, b));
}

TEST(StateChanges, SlicingBreadNamesTheFieldAsDiffDoes) {
  const Model m = build_model(TaskId::SliceBread, {});
  Data d;
  reset(m, d, 3);
  const int knife = testing::find_type(m, d, ObjectType::Knife);
  const int bread = testing::find_type(m, d, ObjectType::Bread);
  ASSERT_TRUE(testing::act(m, d, ActionType::Pickup, knife).action_ok);
  ASSERT_TRUE(go_to(m, d, bread));
  const Data before = d;
  ASSERT_TRUE(
      step(m, d, make_action(ActionType::Slice, testing::visible_index(d, bread))).action_ok);
  const std::vector<StateChange> c = state_changes(m, before, d);
  const std::string all = joined(c);
  const std::string field = "sliced[" + std::to_string(bread) + "]";
  EXPECT_NE(all.find(field + " = " + object_label(m, bread) + ".sliced false→true"),
            std::string::npos)
      << all;
  EXPECT_EQ(object_label(m, bread), "Bread_1");
  // every listed field is one diff_fields reports
  for (const StateChange& x : c) {
    bool found = false;
    diff_fields(before, d, [&](const char* f, int i) {
      found |= x.field == (i >= 0 ? std::string(f) + "[" + std::to_string(i) + "]" : f);
    });
    EXPECT_TRUE(found) << x.field;
  }
}

TEST(StateChanges, PuttingIntoAPotSaysInside) {
  const Model m = build_model(TaskId::CookPotato, {});
  Data d;
  reset(m, d, 2);
  const int potato = testing::find_type(m, d, ObjectType::Potato);
  ASSERT_NE(m.pot, kNone);
  ASSERT_TRUE(testing::act(m, d, ActionType::Pickup, potato).action_ok);
  ASSERT_TRUE(go_to(m, d, m.pot));
  const Data before = d;
  ASSERT_TRUE(step(m, d, make_action(ActionType::Put, testing::visible_index(d, m.pot))).action_ok);
  const std::string all = joined(state_changes(m, before, d));
  EXPECT_NE(all.find("parent[" + std::to_string(potato) + "] = Potato_1 inside Pot_1"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("held_id = held_id Potato_1→nothing"), std::string::npos) << all;
}

}  // namespace
}  // namespace kitchen
