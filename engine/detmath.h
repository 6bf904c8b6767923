// detmath: transcendental functions that give the same bits on every machine.
//
//   double a = engine::detmath::atan2(y, x);
//   float  e = engine::detmath::expf(v);
//
// libm's sin/cos/exp/log/atan2/tanh differ between glibc versions and CPUs (different
// polynomials and FMA use), so simulation, rendering and learning state updates use these
// instead. They are plain IEEE double arithmetic (+ - * /, floor, ldexp, frexp; sqrt is
// exact and may be used directly), compiled with -ffp-contract=off, so the result depends
// only on the input. Float variants evaluate in double and round once.
//
// Measured accuracy against glibc (tests/engine/detmath_test.cc): at most 2 ulp (double;
// tanh 3 ulp)
// over the tested ranges; sin/cos reduce arguments with a 3-part pi/2, exact for
// |x| < 2^20 * pi/2 (past that, accuracy degrades gracefully; callers use small angles).
#pragma once

namespace engine::detmath {

inline constexpr double kPi = 3.14159265358979311600e+00;
inline constexpr double kHalfPi = 1.57079632679489655800e+00;
inline constexpr double kTwoPi = 6.28318530717958623200e+00;
inline constexpr double kLn2 = 6.93147180559945286227e-01;

double exp(double x);
double expm1(double x);
double log(double x);
double sin(double x);
double cos(double x);
void sincos(double x, double* s, double* c);
double atan(double x);
double atan2(double y, double x);
double tanh(double x);
double sigmoid(double x);  // 1 / (1 + exp(-x)), stable for large |x|

inline float expf(float x) {
  return static_cast<float>(exp(x));
}
inline float logf(float x) {
  return static_cast<float>(log(x));
}
inline float sinf(float x) {
  return static_cast<float>(sin(x));
}
inline float cosf(float x) {
  return static_cast<float>(cos(x));
}
inline float atan2f(float y, float x) {
  return static_cast<float>(atan2(y, x));
}
inline float tanhf(float x) {
  return static_cast<float>(tanh(x));
}
inline float sigmoidf(float x) {
  return static_cast<float>(sigmoid(x));
}

inline constexpr double deg2rad(double d) {
  return d * (kPi / 180.0);
}

}  // namespace engine::detmath
