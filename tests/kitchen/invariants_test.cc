// Long random-policy runs on every task, with the world's invariants checked after every
// step: finite poses, objects inside the room, acyclic containment, at most one held object,
// object conservation under slicing, no interpenetration of resting objects.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/collision.h"
#include "kitchen/rules.h"
#include "kitchen/scenarios.h"
#include "kitchen/step.h"

namespace kitchen {
namespace {

void check_invariants(const Model& m, const Data& d, const char* where, int k) {
  int held = 0, expected_active = 0, active = 0;
  for (int i = 0; i < m.num_objects; ++i) {
    const engine::Pose& p = d.pose[i];
    ASSERT_TRUE(std::isfinite(p.p.x) && std::isfinite(p.p.y) && std::isfinite(p.p.z)) << where << k;
    ASSERT_TRUE(std::isfinite(d.aabb[i].lo.x) && std::isfinite(d.aabb[i].hi.y)) << where << k;
    if (d.active[i]) {
      ++active;
      ASSERT_LE(std::fabs(p.p.x), kRoomHalf + 0.1f) << where << k;
      ASSERT_LE(std::fabs(p.p.z), kRoomHalf + 0.1f) << where << k;
      ASSERT_GE(p.p.y, -0.1f) << where << k;
      ASSERT_LE(p.p.y, 2.6f) << where << k;
    }
    held += d.held[i];
    // conservation: every object that is not a slice slot exists; slots exist iff sliced
    if (m.objects[i].slice_of == kNone) ++expected_active;
    if (m.objects[i].slice_of != kNone && d.sliced[m.objects[i].slice_of]) ++expected_active;
    // containment is acyclic: walking parents ends within kMaxObjects hops
    int p2 = d.parent[i], hops = 0;
    while (p2 != kNone && hops <= kMaxObjects) p2 = d.parent[p2], ++hops;
    ASSERT_LE(hops, kMaxObjects) << where << " containment cycle at " << i;
  }
  ASSERT_LE(held, 1) << where << k;
  ASSERT_EQ(held == 1, d.held_id != kNone) << where << k;
  ASSERT_EQ(active, expected_active) << where << k;
}

void check_no_interpenetration(const Model& m, const Data& d, const char* where, int k) {
  for (int a = 0; a < m.num_objects; ++a) {
    if (!d.active[a] || d.held[a] || held_ancestor(d, a)) continue;
    if (catalog(d.type[a]).flags & kStatic) continue;
    for (int b = 0; b < m.num_objects; ++b) {
      if (b == a || !d.active[b] || d.held[b] || held_ancestor(d, b)) continue;
      if (!(catalog(d.type[b]).flags & kStatic) && b < a) continue;  // each small pair once
      if (!engine::overlaps(d.aabb[a], d.aabb[b])) continue;
      const float depth = engine::max_penetration(object_shape(m, d, a), d.pose[a],
                                                  object_shape(m, d, b), d.pose[b]);
      ASSERT_LE(depth, 1e-3f) << where << " step " << k << ": " << type_name(d.type[a]) << " #" << a
                              << " in " << type_name(d.type[b]) << " #" << b;
    }
  }
}

class Invariants : public ::testing::TestWithParam<float> {};

// uniform random policy, and one biased towards reachable interactions (many Puts/Slices)
INSTANTIATE_TEST_SUITE_P(Policies, Invariants, ::testing::Values(0.0f, 0.5f));

// every layout: each puts other objects side by side (layout 2's knife beside the vegetables
// found sliced lettuce overlapping a neighbour, docs/kitchen.md "Physics")
TEST_P(Invariants, HoldAfterEveryStepOfLongRandomRunsOnEveryTask) {
  for (int layout = kFirstLayout; layout <= kLatestLayout; ++layout)
    for (int t = 0; t < kNumTasks; ++t) {
      KitchenConfig cfg;
      cfg.layout = layout;
      const Model m = build_model(static_cast<TaskId>(t), cfg);
      const std::string where =
          std::string(task_slug(m.task)) + " layout " + std::to_string(layout);
      static Data d;
      RandomPolicy pol = RandomPolicy::from_seed(500 + static_cast<std::uint64_t>(t), GetParam());
      reset(m, d, pol.next_episode_seed());
      check_invariants(m, d, where.c_str(), -1);
      check_no_interpenetration(m, d, where.c_str(), -1);
      RandomStepStats stats;
      for (int k = 0; k < 20000; ++k) {
        const StepResult r = random_step(m, d, pol, &stats);
        ASSERT_TRUE(std::isfinite(r.reward));
        check_invariants(m, d, where.c_str(), k);
        // geometry only changes in interaction steps that succeeded
        if (r.action_ok && r.failure == Failure::None)
          check_no_interpenetration(m, d, where.c_str(), k);
        if (HasFatalFailure()) return;
      }
      EXPECT_GT(stats.episodes, 30u);
      if (GetParam() > 0) {
        EXPECT_GT(stats.steps - stats.failed_actions, 2000u);
      }  // interactions did happen
    }
}

// The containment cache equals a fresh recomputation after every step.
TEST_P(Invariants, ContainmentCacheMatchesGeometry) {
  for (int t = 0; t < kNumTasks; ++t) {
    const Model m = build_model(static_cast<TaskId>(t), {});
    static Data d, e;
    RandomPolicy pol = RandomPolicy::from_seed(700 + static_cast<std::uint64_t>(t), GetParam());
    reset(m, d, pol.next_episode_seed());
    for (int k = 0; k < 5000; ++k) {
      random_step(m, d, pol);
      e = d;
      update_containment(m, e);
      for (int i = 0; i < m.num_objects; ++i)
        ASSERT_EQ(d.parent[i], e.parent[i]) << task_slug(m.task) << " " << k;
    }
  }
}

}  // namespace
}  // namespace kitchen
