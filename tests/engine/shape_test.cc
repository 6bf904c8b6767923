// engine/shape: bounds of posed primitives and compounds.
#include "engine/shape.h"

#include <gtest/gtest.h>

namespace engine {
namespace {

TEST(Shape, CompoundBoundsCoverEveryPrimitive) {
  Compound c;
  c.push_back(make_box({0.1f, 0.01f, 0.1f}, {0, -0.05f, 0}));
  c.push_back(make_cylinder(0.02f, 0.1f, {0.2f, 0.0f, 0}));
  const Aabb b = world_aabb(c, {{1, 2, 3}, quat_identity()});
  EXPECT_FLOAT_EQ(b.lo.x, 0.9f);
  EXPECT_FLOAT_EQ(b.hi.x, 1.22f);
  EXPECT_FLOAT_EQ(b.lo.y, 1.9f);
  EXPECT_FLOAT_EQ(b.hi.y, 2.1f);
  EXPECT_FLOAT_EQ(b.lo.z, 2.9f);
}

TEST(Shape, QuarterTurnSwapsExtents) {
  Compound c;
  c.push_back(make_box({0.3f, 0.1f, 0.05f}, {0, 0, 0}));
  const Aabb b = world_aabb(c, {{0, 0, 0}, quat_from_yaw(detmath::kHalfPi)});
  EXPECT_NEAR(b.hi.x, 0.05f, 1e-6f);
  EXPECT_NEAR(b.hi.z, 0.3f, 1e-6f);
}

}  // namespace
}  // namespace engine
