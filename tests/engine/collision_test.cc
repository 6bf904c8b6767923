// engine/collision: FCL primitive queries give the right answers, run heap-free after
// warm-up, and order contacts by owner id.
#include "engine/collision.h"

#include <gtest/gtest.h>

#include "arena/alloc_counter.h"
#include "arena/heap_redirect.h"

namespace engine {
namespace {

Pose at(float x, float y, float z) {
  return {{x, y, z}, quat_identity()};
}

TEST(Collision, BoxBoxOverlapAndSeparation) {
  const Primitive a = make_box({0.1f, 0.1f, 0.1f}, {0, 0, 0});
  EXPECT_TRUE(overlap(a, at(0, 0, 0), a, at(0.15f, 0, 0)));
  EXPECT_FALSE(overlap(a, at(0, 0, 0), a, at(0.21f, 0, 0)));
  EXPECT_FALSE(overlap(a, at(0, 0, 0), a, at(0.0f, 0.2005f, 0)));  // resting gap 0.5 mm
}

TEST(Collision, CylinderAxisIsY) {
  // a tall thin cylinder along y: a box 0.45 m up its axis touches it; one 0.3 m aside does not.
  const Primitive c = make_cylinder(0.05f, 0.5f, {0, 0, 0});
  const Primitive b = make_box({0.02f, 0.02f, 0.02f}, {0, 0, 0});
  EXPECT_TRUE(overlap(c, at(0, 0, 0), b, at(0, 0.45f, 0)));
  EXPECT_FALSE(overlap(c, at(0, 0, 0), b, at(0, 0, 0.3f)));  // would hit if the axis were z
}

TEST(Collision, SphereBoxAndLocalOffsets) {
  Compound s;
  s.push_back(make_sphere(0.05f, {0, 0.1f, 0}));  // offset inside its owner
  Compound box;
  box.push_back(make_box({0.1f, 0.01f, 0.1f}, {0, 0, 0}));
  EXPECT_TRUE(overlap(s, at(0, -0.05f, 0), box, at(0, 0, 0)));
  EXPECT_FALSE(overlap(s, at(0, 0.0f, 0), box, at(0, 0, 0)));
}

TEST(Collision, PenetrationDepthMatchesOverlap) {
  Compound a, b;
  a.push_back(make_box({0.1f, 0.1f, 0.1f}, {0, 0, 0}));
  b.push_back(make_box({0.1f, 0.1f, 0.1f}, {0, 0, 0}));
  EXPECT_NEAR(max_penetration(a, at(0, 0, 0), b, at(0.18f, 0, 0)), 0.02f, 2e-3f);
  EXPECT_EQ(max_penetration(a, at(0, 0, 0), b, at(0.5f, 0, 0)), 0.0f);
}

TEST(Collision, ContactsAreOrderedByOwnerId) {
  Compound a, b;
  a.push_back(make_box({0.1f, 0.1f, 0.1f}, {0, 0, 0}));
  b.push_back(make_box({0.1f, 0.1f, 0.1f}, {0, 0, 0}));
  ContactList l1, l2;
  collide(a, at(0, 0, 0), 7, b, at(0.15f, 0.05f, 0), 3, l1);
  collide(b, at(0.15f, 0.05f, 0), 3, a, at(0, 0, 0), 7, l2);
  ASSERT_GT(l1.items.size(), 0u);
  ASSERT_EQ(l1.items.size(), l2.items.size());
  for (std::size_t k = 0; k < l1.items.size(); ++k) {
    EXPECT_EQ(l1.items[k].id_a, 3);
    EXPECT_EQ(l1.items[k].id_b, 7);
    EXPECT_EQ(l1.items[k].depth, l2.items[k].depth);
    EXPECT_EQ(l1.items[k].point.x, l2.items[k].point.x);
  }
}

TEST(Collision, SortContactsOrdersByIdPairStably) {
  ContactList l;
  const std::uint16_t ids[][2] = {{3, 9}, {1, 4}, {3, 5}, {1, 4}, {0, 7}};
  for (int k = 0; k < 5; ++k)
    l.items.push_back(Contact{ids[k][0], ids[k][1], {static_cast<float>(k), 0, 0}, {0, 1, 0}, 0});
  sort_contacts(l);
  const float order[] = {4, 1, 3, 2, 0};  // by (id_a, id_b); equal pairs keep their order
  for (int k = 0; k < 5; ++k) EXPECT_EQ(l.items[k].point.x, order[k]);
}

TEST(Collision, NoRealHeapAllocationAfterWarmUp) {
  warm_up_collision();
  const Primitive box = make_box({0.1f, 0.1f, 0.1f}, {0, 0, 0});
  const Primitive cyl = make_cylinder(0.1f, 0.1f, {0, 0, 0});
  const Primitive sph = make_sphere(0.1f, {0, 0, 0});
  for (int k = 0; k < 10; ++k) overlap(box, at(0, 0, 0), cyl, at(0.15f, 0, 0));  // warm up
  const std::size_t redirected0 = arena::redirected_allocations();
  arena::AllocGuard guard;
  int hits = 0;
  for (int k = 0; k < 200; ++k) {
    const float x = 0.1f + 0.001f * static_cast<float>(k);
    hits += overlap(box, at(0, 0, 0), box, at(x, 0, 0));
    hits += overlap(box, at(0, 0, 0), cyl, at(x, 0, 0));
    hits += overlap(cyl, at(0, 0, 0), cyl, at(x, 0, 0));
    hits += overlap(sph, at(0, 0, 0), box, at(x, 0, 0));
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(hits, 0);
  // FCL did allocate, but only from the redirect arena
  EXPECT_GT(arena::redirected_allocations(), redirected0);
}

}  // namespace
}  // namespace engine
