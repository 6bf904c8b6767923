// engine/contact_solver: a dropped body falls under gravity and rests on its support's
// contact, deterministically, within the substep bound.
#include "engine/contact_solver.h"

#include <gtest/gtest.h>

#include <cmath>

namespace engine {
namespace {

Pose at(float x, float y, float z) {
  return {{x, y, z}, quat_identity()};
}

TEST(ContactSolver, BoxFallsOntoATableTopAndRests) {
  Compound table, cube;
  table.push_back(make_box({0.5f, 0.05f, 0.5f}, {0, 0, 0}));  // top face at y = 0.05
  cube.push_back(make_box({0.05f, 0.05f, 0.05f}, {0, 0, 0}));
  const Body others[1] = {{&table, at(0, 0, 0), 1}};
  const Body moving[1] = {{&cube, at(0.1f, 0.12f, 0), 2}};  // bottom 2 cm above the top
  const DropResult r = drop_to_rest(moving, 1, others, 1, DropConfig{});
  EXPECT_TRUE(r.rested);
  EXPECT_EQ(r.speed, 0.0f);
  EXPECT_GT(r.contacts, 0);
  // bottom ends on the top face (FCL contact accuracy: well under a millimetre)
  EXPECT_NEAR(0.12f + r.dy - 0.05f, 0.05f, 1e-3f);
  // free fall of 2 cm at 240 Hz takes ~16 substeps: gravity, not teleporting
  EXPECT_GE(r.substeps, 14);
  EXPECT_LE(r.substeps, 20);
  const DropResult again = drop_to_rest(moving, 1, others, 1, DropConfig{});
  EXPECT_EQ(again.dy, r.dy);
  EXPECT_EQ(again.substeps, r.substeps);
}

TEST(ContactSolver, SphereOnACylinderPlateAndCarriedSetsFallTogether) {
  Compound plate, ball, table;
  plate.push_back(make_cylinder(0.11f, 0.01f, {0, 0, 0}));
  ball.push_back(make_sphere(0.04f, {0, 0, 0}));
  table.push_back(make_box({0.5f, 0.05f, 0.5f}, {0, 0, 0}));
  const Body others[1] = {{&table, at(0, 0, 0), 0}};
  // plate bottom 2 cm above the table, ball resting 1 mm above the plate: one rigid set
  const Body moving[2] = {{&plate, at(0, 0.08f, 0), 4}, {&ball, at(0, 0.131f, 0), 5}};
  const DropResult r = drop_to_rest(moving, 2, others, 1, DropConfig{});
  EXPECT_TRUE(r.rested);
  EXPECT_NEAR(0.08f + r.dy - 0.01f, 0.05f, 1e-3f);
}

TEST(ContactSolver, NothingBelowMeansNoRestWithinTheBound) {
  Compound cube;
  cube.push_back(make_box({0.05f, 0.05f, 0.05f}, {0, 0, 0}));
  const Body moving[1] = {{&cube, at(0, 1, 0), 2}};
  DropConfig cfg;
  cfg.max_substeps = 10;
  const DropResult r = drop_to_rest(moving, 1, nullptr, 0, cfg);
  EXPECT_FALSE(r.rested);
  EXPECT_EQ(r.substeps, 10);
  EXPECT_LT(r.dy, 0.0f);
  EXPECT_NEAR(r.speed, 9.81f * 10 / 240, 1e-4f);
}

}  // namespace
}  // namespace engine
