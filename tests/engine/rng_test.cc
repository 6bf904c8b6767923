#include "engine/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

namespace {

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, 8);
  return b;
}

// Golden sequence: a change to seeding or the generator breaks every recorded trace.
TEST(Rng, GoldenSequence) {
  engine::Rng r = engine::Rng::from_seed(42);
  const std::uint64_t expected[4] = {0x15780b2e0c2ec716ull, 0x6104d9866d113a7eull,
                                     0xae17533239e499a1ull, 0xecb8ad4703b360a1ull};
  for (std::uint64_t e : expected) EXPECT_EQ(r.next_u64(), e);
}

// xoshiro256** from the published state (1,2,3,4): first output is 11520, second 0,
// third 1509978240, fourth 1215971899390074240 (the reference implementation).
TEST(Rng, MatchesXoshiroReference) {
  engine::Rng r{{1, 2, 3, 4}};
  EXPECT_EQ(r.next_u64(), 11520u);
  EXPECT_EQ(r.next_u64(), 0u);
  EXPECT_EQ(r.next_u64(), 1509978240u);
  EXPECT_EQ(r.next_u64(), 1215971899390074240u);
}

TEST(Rng, SplitMixReference) {
  std::uint64_t s = 1234567;
  EXPECT_EQ(engine::splitmix64(s), 6457827717110365317ull);
  EXPECT_EQ(engine::splitmix64(s), 3203168211198807973ull);
}

TEST(Rng, UniformInRangeAndMeanHalf) {
  engine::Rng r = engine::Rng::from_seed(7);
  double sum = 0;
  for (int i = 0; i < 100000; ++i) {
    const float u = r.uniform01f();
    ASSERT_GE(u, 0.0f);
    ASSERT_LT(u, 1.0f);
    sum += u;
  }
  EXPECT_NEAR(sum / 100000, 0.5, 0.005);
}

TEST(Rng, BelowIsUnbiasedAndInRange) {
  engine::Rng r = engine::Rng::from_seed(9);
  int counts[7] = {};
  for (int i = 0; i < 70000; ++i) {
    const auto k = r.below(7);
    ASSERT_LT(k, 7u);
    ++counts[k];
  }
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
  EXPECT_EQ(r.below(0), 0u);
}

TEST(Rng, NormalMomentsAndGoldenValue) {
  engine::Rng r = engine::Rng::from_seed(3);
  double s1 = 0, s2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double g = r.normal();
    ASSERT_TRUE(std::isfinite(g));
    s1 += g;
    s2 += g * g;
  }
  EXPECT_NEAR(s1 / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.02);
  engine::Rng g = engine::Rng::from_seed(3);
  EXPECT_EQ(bits(g.normal()), 0xbfe178ee5953f3c2ull);
}

TEST(Rng, StreamsDiffer) {
  engine::Rng a = engine::Rng::from_seed(5, 1), b = engine::Rng::from_seed(5, 2);
  EXPECT_NE(a.next_u64(), b.next_u64());
}

}  // namespace
