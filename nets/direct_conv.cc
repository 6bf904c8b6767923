#include "nets/direct_conv.h"

#include <immintrin.h>

#include <algorithm>
#include <atomic>

namespace nets {

namespace {

std::atomic<bool> g_direct_conv{true};

// Four output rows at once (Eigen's nr): 8 accumulators, so the fused multiply-adds of one
// tap do not wait on each other.
constexpr int kRowsAtOnce = 4;

}  // namespace

bool direct_conv_applies(const Conv2d& c) {
  return c.cout == kDirectConvChannels && c.pad == 0 && c.k * c.k * c.cin <= kMaxDirectTaps &&
         g_direct_conv.load(std::memory_order_relaxed);
}

void set_direct_conv_enabled(bool on) {
  g_direct_conv.store(on, std::memory_order_relaxed);
}

void transpose_conv_weights(const Conv2d& c, const float* w, float* wt) {
  const int taps = c.k * c.k * c.cin;
  for (int o = 0; o < kDirectConvChannels; ++o)
    for (int t = 0; t < taps; ++t) wt[t * kDirectConvChannels + o] = w[o * taps + t];
}

void direct_conv_rows(const Conv2d& c, const float* x, const float* wt, const float* bias,
                      std::int64_t r0, std::int64_t r1, float* y) {
  const int taps = c.k * c.k * c.cin;
  // each tap's offset from its window's first value, in column order (ky, kx, channel)
  int offset[kMaxDirectTaps];
  for (int ky = 0, t = 0; ky < c.k; ++ky)
    for (int kx = 0; kx < c.k; ++kx)
      for (int ch = 0; ch < c.cin; ++ch) offset[t++] = (ky * c.win + kx) * c.cin + ch;
  const std::int64_t pos = static_cast<std::int64_t>(c.hout) * c.wout;
  const std::int64_t img_floats = in_size(c);
  std::int64_t image = r0 / pos;
  int oy = static_cast<int>((r0 % pos) / c.wout), ox = static_cast<int>((r0 % pos) % c.wout);
  const __m256 b0 = _mm256_loadu_ps(bias), b1 = _mm256_loadu_ps(bias + 8);
  for (std::int64_t r = r0; r < r1;) {
    const int rows = static_cast<int>(std::min<std::int64_t>(kRowsAtOnce, r1 - r));
    const float* window[kRowsAtOnce];
    for (int j = 0; j < rows; ++j) {
      window[j] = x + image * img_floats +
                  (static_cast<std::int64_t>(oy) * c.stride * c.win + ox * c.stride) * c.cin;
      if (++ox == c.wout) {
        ox = 0;
        if (++oy == c.hout) {
          oy = 0;
          ++image;
        }
      }
    }
    float* out = y + r * kDirectConvChannels;
    if (rows == kRowsAtOnce) {
      __m256 a0 = _mm256_setzero_ps(), a1 = a0, a2 = a0, a3 = a0;
      __m256 c0 = a0, c1 = a0, c2 = a0, c3 = a0;
      for (int t = 0; t < taps; ++t) {
        const __m256 w0 = _mm256_loadu_ps(wt + t * kDirectConvChannels);
        const __m256 w1 = _mm256_loadu_ps(wt + t * kDirectConvChannels + 8);
        const int o = offset[t];
        const __m256 x0 = _mm256_broadcast_ss(window[0] + o);
        const __m256 x1 = _mm256_broadcast_ss(window[1] + o);
        const __m256 x2 = _mm256_broadcast_ss(window[2] + o);
        const __m256 x3 = _mm256_broadcast_ss(window[3] + o);
        a0 = _mm256_fmadd_ps(w0, x0, a0);
        c0 = _mm256_fmadd_ps(w1, x0, c0);
        a1 = _mm256_fmadd_ps(w0, x1, a1);
        c1 = _mm256_fmadd_ps(w1, x1, c1);
        a2 = _mm256_fmadd_ps(w0, x2, a2);
        c2 = _mm256_fmadd_ps(w1, x2, c2);
        a3 = _mm256_fmadd_ps(w0, x3, a3);
        c3 = _mm256_fmadd_ps(w1, x3, c3);
      }
      _mm256_storeu_ps(out + 0, _mm256_add_ps(b0, a0));
      _mm256_storeu_ps(out + 8, _mm256_add_ps(b1, c0));
      _mm256_storeu_ps(out + 16, _mm256_add_ps(b0, a1));
      _mm256_storeu_ps(out + 24, _mm256_add_ps(b1, c1));
      _mm256_storeu_ps(out + 32, _mm256_add_ps(b0, a2));
      _mm256_storeu_ps(out + 40, _mm256_add_ps(b1, c2));
      _mm256_storeu_ps(out + 48, _mm256_add_ps(b0, a3));
      _mm256_storeu_ps(out + 56, _mm256_add_ps(b1, c3));
    } else {
      for (int j = 0; j < rows; ++j) {
        __m256 a = _mm256_setzero_ps(), b = a;
        for (int t = 0; t < taps; ++t) {
          const __m256 xv = _mm256_broadcast_ss(window[j] + offset[t]);
          a = _mm256_fmadd_ps(_mm256_loadu_ps(wt + t * kDirectConvChannels), xv, a);
          b = _mm256_fmadd_ps(_mm256_loadu_ps(wt + t * kDirectConvChannels + 8), xv, b);
        }
        _mm256_storeu_ps(out + j * kDirectConvChannels, _mm256_add_ps(b0, a));
        _mm256_storeu_ps(out + j * kDirectConvChannels + 8, _mm256_add_ps(b1, b));
      }
    }
    r += rows;
  }
}

}  // namespace nets
