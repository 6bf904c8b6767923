// kitchen::check_data: every state the kitchen reaches passes; forged fields are named.
#include "kitchen/data_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>

#include "kitchen/scenarios.h"
#include "kitchen/step.h"

namespace kitchen {
namespace {

// Random runs that pick up, open, slice and fill (interaction bias 0.5) on every task: no
// reached state is refused.
TEST(DataCheck, EveryReachedStatePasses) {
  for (int t = 0; t < kNumTasks; ++t) {
    const Model m = build_model(static_cast<TaskId>(t), {});
    auto d = std::make_unique<Data>();
    RandomPolicy pol = RandomPolicy::from_seed(900 + static_cast<std::uint64_t>(t), 0.5f);
    reset(m, *d, pol.next_episode_seed());
    std::string why;
    for (int k = 0; k < 3000; ++k) {
      ASSERT_TRUE(check_data(m, *d, &why)) << task_slug(m.task) << " step " << k << ": " << why;
      random_step(m, *d, pol);
    }
  }
}

TEST(DataCheck, ForgedFieldsAreRefusedByName) {
  const Model m = build_model(TaskId::SliceBread, {});
  auto base = std::make_unique<Data>();
  reset(m, *base, 3);
  std::string why;
  ASSERT_TRUE(check_data(m, *base, &why)) << why;
  // a small object that can move, and a piece of furniture
  int small = -1, fixture = -1;
  for (int i = 0; i < m.num_objects; ++i) {
    const bool is_static = (catalog(m.objects[i].type).flags & kStatic) != 0;
    if (base->active[i] && !is_static && small < 0) small = i;
    if (is_static && fixture < 0) fixture = i;
  }
  ASSERT_GE(small, 0);
  ASSERT_GE(fixture, 0);
  const std::string s = std::to_string(small), f = std::to_string(fixture);
  struct Case {
    const char* name;
    std::function<void(Data&)> forge;
    std::string field;
  };
  const Case cases[] = {
      {"parent out of range", [&](Data& d) { d.parent[small] = 300; }, "parent[" + s + "]"},
      {"held_id without held", [&](Data& d) { d.held_id = static_cast<std::uint16_t>(small); },
       "held_id"},
      {"NaN pose", [&](Data& d) { d.pose[small].p.x = std::numeric_limits<float>::quiet_NaN(); },
       "pose[" + s + "]"},
      {"pose far away", [&](Data& d) { d.pose[small].p.y = 1e30f; }, "pose[" + s + "]"},
      {"furniture moved", [&](Data& d) { d.pose[fixture].p.x += 0.25f; }, "pose[" + f + "]"},
      {"agent off the grid", [](Data& d) { d.agent_ix = 50; }, "agent's cell"},
      {"yaw", [](Data& d) { d.agent_yaw = 4; }, "agent_yaw"},
      {"flag 2", [&](Data& d) { d.dirty[small] = 2; }, "flag"},
      {"open fraction", [&](Data& d) { d.open_fraction[small] = 1.5f; },
       "open_fraction[" + s + "]"},
      {"stale bounds", [&](Data& d) { d.aabb[small].hi.x += 0.5f; }, "aabb[" + s + "]"},
      {"moved without its bounds", [&](Data& d) { d.pose[small].p.x += 0.01f; }, "aabb[" + s + "]"},
      {"type", [&](Data& d) { d.type[small] = static_cast<ObjectType>(200); }, "type[" + s + "]"},
      {"tail not zero", [](Data& d) { d.cooked[kMaxObjects - 1] = 1; }, "cooked"},
      {"step beyond the limit", [](Data& d) { d.step_count = 100000; }, "step_count"},
      {"visible list",
       [](Data& d) {
         d.visible = VisibleList{};
         d.visible.push_back(kMaxObjects + 3);
       },
       "visible[0]"},
  };
  for (const Case& c : cases) {
    auto d = std::make_unique<Data>(*base);
    c.forge(*d);
    why.clear();
    EXPECT_FALSE(check_data(m, *d, &why)) << c.name;
    EXPECT_NE(why.find(c.field), std::string::npos) << c.name << ": " << why;
  }
}

}  // namespace
}  // namespace kitchen
