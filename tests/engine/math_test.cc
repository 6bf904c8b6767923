#include "engine/math.h"

#include <gtest/gtest.h>

namespace {

TEST(Math, YawQuarterTurnMapsNorthToEast) {
  // yaw +90 degrees about +y turns +z (North) into +x.
  const engine::Quat q = engine::quat_from_yaw(engine::detmath::kHalfPi);
  const engine::Vec3 v = engine::rotate(q, {0, 0, 1});
  EXPECT_NEAR(v.x, 1.0f, 1e-6f);
  EXPECT_NEAR(v.y, 0.0f, 1e-6f);
  EXPECT_NEAR(v.z, 0.0f, 1e-6f);
}

TEST(Math, InverseTransformUndoesTransform) {
  const engine::Pose p{{1, 2, 3}, engine::quat_from_axis_angle({1, 1, 0}, 0.7)};
  const engine::Vec3 w = engine::transform(p, {0.3f, -0.2f, 0.9f});
  const engine::Vec3 l = engine::inverse_transform(p, w);
  EXPECT_NEAR(l.x, 0.3f, 1e-5f);
  EXPECT_NEAR(l.y, -0.2f, 1e-5f);
  EXPECT_NEAR(l.z, 0.9f, 1e-5f);
  const engine::Pose id = engine::compose(p, engine::inverse(p));
  EXPECT_NEAR(id.p.x, 0.0f, 1e-5f);
  EXPECT_NEAR(id.q.w, 1.0f, 1e-5f);
}

TEST(Math, AabbOverlapIsInclusive) {
  const engine::Aabb a{{0, 0, 0}, {1, 1, 1}}, b{{1, 0, 0}, {2, 1, 1}}, c{{1.01f, 0, 0}, {2, 1, 1}};
  EXPECT_TRUE(engine::overlaps(a, b));
  EXPECT_FALSE(engine::overlaps(a, c));
}

}  // namespace
