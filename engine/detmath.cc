#include "engine/detmath.h"

#include <cmath>  // only exact operations: floor, ldexp, frexp, copysign, isnan, isinf

namespace engine::detmath {

namespace {
// ln 2 split so that k * kLn2Hi is exact for |k| < 2^20 (fdlibm's constants).
constexpr double kLn2Hi = 6.93147180369123816490e-01;
constexpr double kLn2Lo = 1.90821492927058770002e-10;
constexpr double kInvLn2 = 1.44269504088896338700e+00;
// pi/2 in three parts of 33 bits each (fdlibm's pio2_1, pio2_2, pio2_3).
constexpr double kPio2_1 = 1.57079632673412561417e+00;
constexpr double kPio2_2 = 6.07710050630396597660e-11;
constexpr double kPio2_3 = 2.02226624871116645580e-21;
constexpr double kTwoOverPi = 6.36619772367581382433e-01;
constexpr double kPio2Lo = 6.12323399573676603587e-17;  // pi/2 - kHalfPi
constexpr double kPio4 = 7.85398163397448278999e-01;
constexpr double kPio4Lo = 3.06161699786838301793e-17;
constexpr double kPiLo = 1.22464679914735317720e-16;

// Taylor coefficients 1/n!, n = 0..17.
constexpr double kInvFact[18] = {1.0,
                                 1.0,
                                 1.0 / 2,
                                 1.0 / 6,
                                 1.0 / 24,
                                 1.0 / 120,
                                 1.0 / 720,
                                 1.0 / 5040,
                                 1.0 / 40320,
                                 1.0 / 362880,
                                 1.0 / 3628800,
                                 1.0 / 39916800,
                                 1.0 / 479001600,
                                 1.0 / 6227020800.0,
                                 1.0 / 87178291200.0,
                                 1.0 / 1307674368000.0,
                                 1.0 / 20922789888000.0,
                                 1.0 / 355687428096000.0};

// exp(r) - 1 for |r| <= ln2/2, by Taylor to r^14 (truncation < 1e-17 relative).
// The leading r is added last and exactly, so the result is within about 1 ulp.
double expm1_small(double r) {
  double p = kInvFact[14];
  for (int n = 13; n >= 2; --n) p = p * r + kInvFact[n];
  return r + r * r * p;
}

// sin and cos on [-pi/4, pi/4].
double sin_kernel(double r) {
  const double r2 = r * r;
  double p = kInvFact[17];
  for (int n = 15; n >= 3; n -= 2) p = p * r2 + ((n / 2) % 2 ? -kInvFact[n] : kInvFact[n]);
  // p = 1/3! terms folded: sin r = r + r^3 * (-1/6 + r^2/120 - ...)
  return r + r * r2 * p;
}
double cos_kernel(double r) {
  const double r2 = r * r;
  double p = kInvFact[16];
  for (int n = 14; n >= 4; n -= 2) p = p * r2 + ((n / 2) % 2 ? -kInvFact[n] : kInvFact[n]);
  // cos r = 1 - r^2/2 + r^4 * (1/24 - r^2/720 + ...)
  const double hr2 = 0.5 * r2;
  const double w = 1.0 - hr2;
  return w + (((1.0 - w) - hr2) + r2 * r2 * p);
}

// atan on |t| <= tan(pi/8) by its alternating series to t^45.
double atan_kernel(double t) {
  const double t2 = t * t;
  double p = 0.0;
  for (int k = 22; k >= 1; --k) p = p * t2 + ((k % 2) ? -1.0 : 1.0) / (2 * k + 1);
  return t + t * t2 * p;
}

// Reduces x to r in [-pi/4, pi/4] with x = k * pi/2 + r; returns k mod 4.
int reduce_half_pi(double x, double* r) {
  const double k = std::floor(x * kTwoOverPi + 0.5);
  *r = ((x - k * kPio2_1) - k * kPio2_2) - k * kPio2_3;
  const double k4 = k - 4.0 * std::floor(k * 0.25);
  return static_cast<int>(k4);
}
}  // namespace

double exp(double x) {
  if (std::isnan(x)) return x;
  if (x > 709.782712893383973096) return HUGE_VAL;
  if (x < -745.13321910194110842) return 0.0;
  const double k = std::floor(x * kInvLn2 + 0.5);
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;
  const double p = 1.0 + expm1_small(r);
  return std::ldexp(p, static_cast<int>(k));
}

double expm1(double x) {
  if (std::isnan(x)) return x;
  if (x > -0.34657359027997264 && x < 0.34657359027997264) return expm1_small(x);
  if (x < -40.0) return -1.0;
  if (x > 709.0) return exp(x);
  // expm1(x) = 2^k expm1(r) + (2^k - 1): no cancellation against a rounded exp(x).
  const double k = std::floor(x * kInvLn2 + 0.5);
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;
  const int ki = static_cast<int>(k);
  return std::ldexp(expm1_small(r), ki) + (std::ldexp(1.0, ki) - 1.0);
}

double log(double x) {
  if (std::isnan(x) || x < 0.0) return std::nan("");
  if (x == 0.0) return -HUGE_VAL;
  if (std::isinf(x)) return x;
  int e = 0;
  double m = std::frexp(x, &e);  // x = m * 2^e, m in [0.5, 1)
  if (m < 0.70710678118654752440) {
    m *= 2.0;
    e -= 1;
  }
  const double f = (m - 1.0) / (m + 1.0);
  const double s = f * f;
  double p = 0.0;
  for (int k = 12; k >= 1; --k) p = p * s + 1.0 / (2 * k + 1);
  const double lm = 2.0 * f + 2.0 * f * s * p;
  const double de = static_cast<double>(e);
  return de * kLn2Hi + (lm + de * kLn2Lo);
}

double sin(double x) {
  if (std::isnan(x) || std::isinf(x)) return std::nan("");
  double r = 0.0;
  switch (reduce_half_pi(x, &r)) {
    case 0:
      return sin_kernel(r);
    case 1:
      return cos_kernel(r);
    case 2:
      return -sin_kernel(r);
    default:
      return -cos_kernel(r);
  }
}

double cos(double x) {
  if (std::isnan(x) || std::isinf(x)) return std::nan("");
  double r = 0.0;
  switch (reduce_half_pi(x, &r)) {
    case 0:
      return cos_kernel(r);
    case 1:
      return -sin_kernel(r);
    case 2:
      return -cos_kernel(r);
    default:
      return sin_kernel(r);
  }
}

void sincos(double x, double* s, double* c) {
  *s = sin(x);
  *c = cos(x);
}

double atan(double x) {
  if (std::isnan(x)) return x;
  const double a = x < 0 ? -x : x;
  double r;
  if (a > 2.41421356237309492343) {  // tan(3 pi / 8)
    r = kHalfPi - (atan_kernel(1.0 / a) - kPio2Lo);
  } else if (a > 0.41421356237309503300) {  // tan(pi / 8)
    r = kPio4 + (atan_kernel((a - 1.0) / (a + 1.0)) + kPio4Lo);
  } else {
    r = atan_kernel(a);
  }
  return x < 0 ? -r : r;
}

double atan2(double y, double x) {
  if (std::isnan(x) || std::isnan(y)) return x + y;
  if (y == 0.0) {
    if (std::signbit(x)) return std::copysign(kPi, y);
    return y;  // +-0 keeps its sign
  }
  if (x == 0.0) return std::copysign(kHalfPi, y);
  if (std::isinf(x)) {
    if (std::isinf(y)) return std::copysign(std::signbit(x) ? 3.0 * kPio4 : kPio4, y);
    return std::signbit(x) ? std::copysign(kPi, y) : std::copysign(0.0, y);
  }
  if (std::isinf(y)) return std::copysign(kHalfPi, y);
  const double t = atan(y / x);
  if (!std::signbit(x)) return t;
  return std::signbit(y) ? (t - kPiLo) - kPi : (t + kPiLo) + kPi;
}

double tanh(double x) {
  if (std::isnan(x)) return x;
  const double a = x < 0 ? -x : x;
  if (a > 22.0) return std::copysign(1.0, x);
  if (a < 0x1.0p-28) return x;
  const double e = expm1(2.0 * a);
  return std::copysign(e / (e + 2.0), x);
}

double sigmoid(double x) {
  if (x >= 0) return 1.0 / (1.0 + exp(-x));
  const double e = exp(x);
  return e / (1.0 + e);
}

}  // namespace engine::detmath
