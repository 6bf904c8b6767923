// Finite-difference gradient checks shared by the nets tests.
//
//   auto loss = [&] { ...forward...; return sum_of(y * r); };   // double
//   nets_test::check_grad(x, analytic_dx, n, loss, "dx");
//
// Central differences in float inputs with step h: the forward passes run in float, so
// the numerical gradient carries ~1e-7 |L| / h of rounding noise; tolerances below are
// abs 2e-3 + rel 2e-2 at h = 1e-2 (documented in docs/nets.md). With skip_kinks, entries whose
// left and right one-sided slopes disagree sit on a LeakyReLU kink and are skipped; at most a
// quarter of the checked entries may be skipped.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "engine/rng.h"

namespace nets_test {

inline void fill_uniform(float* x, std::size_t n, engine::Rng& rng, float lo = -1.f,
                         float hi = 1.f) {
  for (std::size_t i = 0; i < n; ++i) x[i] = rng.uniformf(lo, hi);
}

inline double dot(const float* a, const float* b, std::size_t n) {
  double s = 0;
  for (std::size_t i = 0; i < n; ++i) s += static_cast<double>(a[i]) * b[i];
  return s;
}

// Checks up to max_checks entries (spread evenly) of analytic against central differences.
inline void check_grad(float* x, const float* analytic, std::size_t n,
                       const std::function<double()>& loss, const char* what, float h = 1e-2f,
                       double abs_tol = 2e-3, double rel_tol = 2e-2, std::size_t max_checks = 40,
                       bool skip_kinks = false) {
  const std::size_t stride = std::max<std::size_t>(1, n / max_checks);
  int bad = 0, checked = 0, kinks = 0;
  const double l0 = loss();
  for (std::size_t i = 0; i < n; i += stride) {
    const float x0 = x[i];
    x[i] = x0 + h;
    const double lp = loss();
    x[i] = x0 - h;
    const double lm = loss();
    x[i] = x0;
    const double num = (lp - lm) / (2.0 * h);
    const double a = analytic[i];
    // A LeakyReLU kink inside [x - h, x + h] makes the two one-sided slopes disagree;
    // such entries say nothing about the analytic gradient and are skipped (counted).
    const double right = (lp - l0) / h, left = (l0 - lm) / h;
    ++checked;
    if (skip_kinks &&
        std::fabs(right - left) > abs_tol + rel_tol * std::max(std::fabs(right), std::fabs(left))) {
      ++kinks;
      continue;
    }
    if (std::fabs(num - a) > abs_tol + rel_tol * std::max(std::fabs(num), std::fabs(a))) {
      if (++bad <= 5)
        ADD_FAILURE() << what << "[" << i << "]: analytic " << a << " numeric " << num;
    }
  }
  EXPECT_EQ(bad, 0) << what;
  EXPECT_LE(kinks * 4, checked) << what << ": too many entries at kinks (" << kinks << "/"
                                << checked << ")";
}

}  // namespace nets_test
