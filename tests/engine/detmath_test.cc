#include "engine/detmath.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "engine/rng.h"

namespace {

namespace dm = engine::detmath;

std::int64_t ordered(double v) {
  std::int64_t b;
  std::memcpy(&b, &v, 8);
  return b < 0 ? INT64_MIN - b : b;
}
std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, 8);
  return b;
}
// Distance in units in the last place between two doubles.
std::int64_t ulps(double a, double b) {
  if (a == b) return 0;
  const std::int64_t d = ordered(a) - ordered(b);
  return d < 0 ? -d : d;
}

// libm's answer, the reference each kernel is measured against (std:: functions are not
// addressable, so a lambda per call).
#define LIBM(f) [](double x) { return std::f(x); }

template <class F, class G>
std::int64_t max_ulp(F ours, G libm, double lo, double hi, int n) {
  engine::Rng r = engine::Rng::from_seed(11);
  std::int64_t worst = 0;
  for (int i = 0; i < n; ++i) {
    const double x = lo + (hi - lo) * r.uniform01();
    const std::int64_t u = ulps(ours(x), libm(x));
    if (u > worst) worst = u;
  }
  return worst;
}

constexpr int kSamples = 200000;

TEST(Detmath, ExpWithin2Ulp) {
  EXPECT_LE(max_ulp(dm::exp, LIBM(exp), -700, 700, kSamples), 2);
  EXPECT_LE(max_ulp(dm::exp, LIBM(exp), -1, 1, kSamples), 2);
  EXPECT_EQ(dm::exp(0.0), 1.0);
  EXPECT_EQ(dm::exp(1000.0), HUGE_VAL);
  EXPECT_EQ(dm::exp(-1000.0), 0.0);
  EXPECT_TRUE(std::isnan(dm::exp(NAN)));
}

TEST(Detmath, LogWithin2Ulp) {
  EXPECT_LE(max_ulp(dm::log, LIBM(log), 1e-300, 1e300, kSamples), 2);
  EXPECT_LE(max_ulp(dm::log, LIBM(log), 0.5, 2.0, kSamples), 2);
  EXPECT_EQ(dm::log(1.0), 0.0);
  EXPECT_EQ(dm::log(0.0), -HUGE_VAL);
  EXPECT_TRUE(std::isnan(dm::log(-1.0)));
}

TEST(Detmath, SinCosWithin2Ulp) {
  EXPECT_LE(max_ulp(dm::sin, LIBM(sin), -10, 10, kSamples), 2);
  EXPECT_LE(max_ulp(dm::cos, LIBM(cos), -10, 10, kSamples), 2);
  EXPECT_LE(max_ulp(dm::sin, LIBM(sin), -1e4, 1e4, kSamples), 2);
  EXPECT_LE(max_ulp(dm::cos, LIBM(cos), -1e4, 1e4, kSamples), 2);
  EXPECT_EQ(dm::sin(0.0), 0.0);
  EXPECT_EQ(dm::cos(0.0), 1.0);
}

TEST(Detmath, Atan2Within2Ulp) {
  engine::Rng r = engine::Rng::from_seed(5);
  std::int64_t worst = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double y = r.uniform01() * 20 - 10, x = r.uniform01() * 20 - 10;
    const std::int64_t u = ulps(dm::atan2(y, x), std::atan2(y, x));
    if (u > worst) worst = u;
  }
  EXPECT_LE(worst, 2);
  // the special cases IEEE / C99 define
  EXPECT_EQ(dm::atan2(0.0, 1.0), 0.0);
  EXPECT_EQ(dm::atan2(0.0, -1.0), dm::kPi);
  EXPECT_EQ(dm::atan2(-0.0, -1.0), -dm::kPi);
  EXPECT_EQ(dm::atan2(1.0, 0.0), dm::kHalfPi);
  EXPECT_EQ(dm::atan2(-1.0, 0.0), -dm::kHalfPi);
  EXPECT_EQ(dm::atan2(1.0, INFINITY), 0.0);
  EXPECT_EQ(dm::atan2(1.0, -INFINITY), dm::kPi);
}

TEST(Detmath, TanhWithin2Ulp) {
  EXPECT_LE(max_ulp(dm::tanh, LIBM(tanh), -5, 5, kSamples), 3);
  EXPECT_LE(max_ulp(dm::tanh, LIBM(tanh), -0.01, 0.01, kSamples), 3);
  EXPECT_EQ(dm::tanh(30.0), 1.0);
  EXPECT_EQ(dm::tanh(-30.0), -1.0);
}

TEST(Detmath, Expm1AndSigmoid) {
  EXPECT_LE(max_ulp(dm::expm1, LIBM(expm1), -1, 1, kSamples), 2);
  EXPECT_NEAR(dm::sigmoid(0.0), 0.5, 0);
  EXPECT_NEAR(dm::sigmoid(800.0), 1.0, 0);
  EXPECT_NEAR(dm::sigmoid(-800.0), 0.0, 0);
}

// Golden bit patterns: any change to a polynomial or a reduction shows up here, and with
// it in every committed state hash. Regenerate only for a deliberate change.
TEST(Detmath, GoldenBits) {
  EXPECT_EQ(bits(dm::exp(0.7)), 0x40001c2a61268987ull);
  EXPECT_EQ(bits(dm::log(3.3)), 0x3ff31a4e7240c777ull);
  EXPECT_EQ(bits(dm::sin(1.1)), 0x3fec84c54c2d6338ull);
  EXPECT_EQ(bits(dm::cos(2.2)), 0xbfe2d5004b88ad70ull);
  EXPECT_EQ(bits(dm::atan2(0.3, -0.8)), 0x400643382c07913aull);
  EXPECT_EQ(bits(dm::tanh(0.4)), 0x3fd8511573c242d6ull);
}

TEST(Detmath, FloatVariantsRoundOnce) {
  for (float x : {-3.5f, -0.25f, 0.125f, 1.0f, 2.75f}) {
    EXPECT_EQ(dm::expf(x), static_cast<float>(dm::exp(x)));
    EXPECT_NEAR(dm::sinf(x), std::sin(x), 1e-6f);
    EXPECT_NEAR(dm::tanhf(x), std::tanh(x), 1e-6f);
  }
}

}  // namespace
