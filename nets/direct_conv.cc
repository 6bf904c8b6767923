#include "nets/direct_conv.h"

#include <immintrin.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cstring>

#include "nets/im2col.h"

namespace nets {

namespace {

std::atomic<bool> g_direct_conv{true};

// Four output rows at once: Eigen's nr, and 8 (16 channels) or 12 (32 channels)
// accumulators, so the fused multiply-adds of one tap do not wait on each other.
constexpr int kRowsAtOnce = 4;
// The one-packet kernel's peeling: its even/odd accumulators cover the first taps & ~7.
constexpr int kPeel = 8;

int taps_of(const Conv2d& c) {
  return c.k * c.k * c.cin;
}

// 16 channels: each row's taps read in place from its window (no padding).
void rows16(const Conv2d& c, const float* x, const float* wt, const float* bias, std::int64_t r0,
            std::int64_t r1, float* y) {
  constexpr int kC = 16;
  const int taps = taps_of(c);
  int offset[kMaxDirectTaps16];
  tap_offsets(c, offset);
  ConvPosition at = conv_position(c, r0);
  const __m256 b0 = _mm256_loadu_ps(bias), b1 = _mm256_loadu_ps(bias + 8);
  for (std::int64_t r = r0; r < r1;) {
    const int rows = static_cast<int>(std::min<std::int64_t>(kRowsAtOnce, r1 - r));
    const float* window[kRowsAtOnce];
    for (int j = 0; j < rows; ++j, next_position(c, at)) window[j] = window_start(c, x, at);
    float* out = y + r * kC;
    if (rows == kRowsAtOnce) {
      __m256 a0 = _mm256_setzero_ps(), a1 = a0, a2 = a0, a3 = a0;
      __m256 c0 = a0, c1 = a0, c2 = a0, c3 = a0;
      for (int t = 0; t < taps; ++t) {
        const __m256 w0 = _mm256_loadu_ps(wt + t * kC);
        const __m256 w1 = _mm256_loadu_ps(wt + t * kC + 8);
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
          a = _mm256_fmadd_ps(_mm256_loadu_ps(wt + t * kC), xv, a);
          b = _mm256_fmadd_ps(_mm256_loadu_ps(wt + t * kC + 8), xv, b);
        }
        _mm256_storeu_ps(out + j * kC, _mm256_add_ps(b0, a));
        _mm256_storeu_ps(out + j * kC + 8, _mm256_add_ps(b1, b));
      }
    }
    r += rows;
  }
}

// 32 channels, 4 rows whose tap t is row[j][offset[t]]: channels 0-23 as Eigen's
// three-packet kernel (taps in order), 24-31 as its one-packet kernel on 4 columns (even
// and odd taps apart over the peeled taps).
void group32(const float* const* row, const int* offset, int taps, const float* wt,
             const float* bias, float* out) {
  constexpr int kC = 32;
  {
    __m256 acc[kRowsAtOnce][3];
    for (auto& row : acc)
      for (__m256& a : row) a = _mm256_setzero_ps();
    for (int t = 0; t < taps; ++t) {
      const float* w = wt + t * kC;
      const __m256 w0 = _mm256_loadu_ps(w), w1 = _mm256_loadu_ps(w + 8),
                   w2 = _mm256_loadu_ps(w + 16);
      for (int j = 0; j < kRowsAtOnce; ++j) {
        const __m256 xv = _mm256_broadcast_ss(row[j] + offset[t]);
        acc[j][0] = _mm256_fmadd_ps(w0, xv, acc[j][0]);
        acc[j][1] = _mm256_fmadd_ps(w1, xv, acc[j][1]);
        acc[j][2] = _mm256_fmadd_ps(w2, xv, acc[j][2]);
      }
    }
    for (int j = 0; j < kRowsAtOnce; ++j)
      for (int p = 0; p < 3; ++p)
        _mm256_storeu_ps(out + j * kC + 8 * p,
                         _mm256_add_ps(_mm256_loadu_ps(bias + 8 * p), acc[j][p]));
  }
  const int peeled = taps & ~(kPeel - 1);
  __m256 even[kRowsAtOnce], odd[kRowsAtOnce];
  for (int j = 0; j < kRowsAtOnce; ++j) even[j] = odd[j] = _mm256_setzero_ps();
  for (int t = 0; t < peeled; t += 2) {
    const __m256 we = _mm256_loadu_ps(wt + t * kC + 24);
    const __m256 wo = _mm256_loadu_ps(wt + (t + 1) * kC + 24);
    for (int j = 0; j < kRowsAtOnce; ++j) {
      even[j] = _mm256_fmadd_ps(we, _mm256_broadcast_ss(row[j] + offset[t]), even[j]);
      odd[j] = _mm256_fmadd_ps(wo, _mm256_broadcast_ss(row[j] + offset[t + 1]), odd[j]);
    }
  }
  for (int j = 0; j < kRowsAtOnce; ++j) even[j] = _mm256_add_ps(even[j], odd[j]);
  for (int t = peeled; t < taps; ++t) {
    const __m256 w = _mm256_loadu_ps(wt + t * kC + 24);
    for (int j = 0; j < kRowsAtOnce; ++j)
      even[j] = _mm256_fmadd_ps(w, _mm256_broadcast_ss(row[j] + offset[t]), even[j]);
  }
  const __m256 b3 = _mm256_loadu_ps(bias + 24);
  for (int j = 0; j < kRowsAtOnce; ++j)
    _mm256_storeu_ps(out + j * kC + 24, _mm256_add_ps(b3, even[j]));
}

// 32 channels, one of a call's last rows: every channel's taps in order.
void row32(const float* row, const int* offset, int taps, const float* wt, const float* bias,
           float* out) {
  constexpr int kC = 32;
  __m256 a0 = _mm256_setzero_ps(), a1 = a0, a2 = a0, a3 = a0;
  for (int t = 0; t < taps; ++t) {
    const float* w = wt + t * kC;
    const __m256 xv = _mm256_broadcast_ss(row + offset[t]);
    a0 = _mm256_fmadd_ps(_mm256_loadu_ps(w), xv, a0);
    a1 = _mm256_fmadd_ps(_mm256_loadu_ps(w + 8), xv, a1);
    a2 = _mm256_fmadd_ps(_mm256_loadu_ps(w + 16), xv, a2);
    a3 = _mm256_fmadd_ps(_mm256_loadu_ps(w + 24), xv, a3);
  }
  _mm256_storeu_ps(out, _mm256_add_ps(_mm256_loadu_ps(bias), a0));
  _mm256_storeu_ps(out + 8, _mm256_add_ps(_mm256_loadu_ps(bias + 8), a1));
  _mm256_storeu_ps(out + 16, _mm256_add_ps(_mm256_loadu_ps(bias + 16), a2));
  _mm256_storeu_ps(out + 24, _mm256_add_ps(_mm256_loadu_ps(bias + 24), a3));
}

// A padded layer's image copied with its zero border, so that its windows are read in
// place as an unpadded layer's: up to 8,192 floats (a 64 px patch's 66 x 66 x 1 is 4,356).
constexpr std::int64_t kMaxPaddedFloats = 8192;

// The taps are read in place from the windows: of the images themselves without padding,
// of padded copies (two, for a group of 4 rows across two images) with it, or, for a padded
// image too large for those or of fewer than 4 positions, from the columns of 4 rows at a
// time built on the stack (8 KB at most, in L1 while the kernels read them).
void rows32(const Conv2d& c, const float* x, const float* wt, const float* bias, std::int64_t r0,
            std::int64_t r1, float* y) {
  constexpr int kC = 32;
  const int taps = taps_of(c);
  const Conv2d u = unpadded(c);
  const std::int64_t padded_floats = in_size(u);
  const bool copies = c.pad > 0 && padded_floats <= kMaxPaddedFloats &&
                      static_cast<std::int64_t>(c.hout) * c.wout >= kRowsAtOnce;
  const bool columns = c.pad > 0 && !copies;
  int offset[kMaxDirectTaps32];
  if (columns)
    for (int t = 0; t < taps; ++t) offset[t] = t;
  else
    tap_offsets(u, offset);
  alignas(32) float cols[kRowsAtOnce * kMaxDirectTaps32];
  alignas(32) float padded[2][kMaxPaddedFloats];
  std::int64_t padded_image[2] = {-1, -1};
  ConvPosition at = conv_position(c, r0);
  const std::int64_t grouped = r0 + (r1 - r0) / kRowsAtOnce * kRowsAtOnce;
  for (std::int64_t r = r0; r < r1;) {
    const int rows = r < grouped ? kRowsAtOnce : 1;
    const float* row[kRowsAtOnce];
    for (int j = 0; j < rows; ++j, next_position(c, at)) {
      const float* img = x + at.image * in_size(c);
      if (columns) {
        im2col_row(c, img, at.oy, at.ox, cols + j * taps);
        row[j] = cols + j * taps;
      } else if (copies) {
        const int slot = static_cast<int>(at.image & 1);
        if (padded_image[slot] != at.image) {
          pad_image(c, img, padded[slot]);
          padded_image[slot] = at.image;
        }
        ConvPosition in_copy = at;
        in_copy.image = 0;
        row[j] = window_start(u, padded[slot], in_copy);
      } else {
        row[j] = window_start(c, x, at);
      }
    }
    if (rows == kRowsAtOnce)
      group32(row, offset, taps, wt, bias, y + r * kC);
    else
      row32(row[0], offset, taps, wt, bias, y + r * kC);
    r += rows;
  }
}

}  // namespace

bool direct_conv_applies(const Conv2d& c) {
  if (!g_direct_conv.load(std::memory_order_relaxed)) return false;
  const int taps = taps_of(c);
  if (c.cout == 16) return c.pad == 0 && taps <= kMaxDirectTaps16;
  return c.cout == 32 && taps <= kMaxDirectTaps32;
}

bool direct_conv_call_fits(const Conv2d& c, std::int64_t rows) {
  if (rows < 2) return false;
  // as Eigen's gemm_blocking_space for Y^T = W X^T: kc over the taps, mc over the channels,
  // nc over the rows. Channel blocks of a multiple of mr (24: three packets) send every
  // channel to the kernel it has in one block; row blocks of a multiple of 4 keep every
  // group of 4 rows where it was.
  constexpr Eigen::Index kMr = Eigen::internal::gebp_traits<float, float>::mr;
  Eigen::Index kc = taps_of(c), mc = c.cout, nc = rows;
  Eigen::internal::computeProductBlockingSizes<float, float, 1>(kc, mc, nc, Eigen::Index{1});
  return kc == taps_of(c) && (mc >= c.cout || mc % kMr == 0) &&
         (nc >= rows || nc % kRowsAtOnce == 0);
}

void set_direct_conv_enabled(bool on) {
  g_direct_conv.store(on, std::memory_order_relaxed);
}
bool direct_conv_enabled() {
  return g_direct_conv.load(std::memory_order_relaxed);
}

void transpose_conv_weights(const Conv2d& c, const float* w, float* wt) {
  const int taps = taps_of(c);
  for (int o = 0; o < c.cout; ++o)
    for (int t = 0; t < taps; ++t) wt[t * c.cout + o] = w[o * taps + t];
}

void direct_conv_rows(const Conv2d& c, const float* x, const float* wt, const float* bias,
                      std::int64_t r0, std::int64_t r1, float* y) {
  if (c.cout == 16)
    rows16(c, x, wt, bias, r0, r1, y);
  else
    rows32(c, x, wt, bias, r0, r1, y);
}

}  // namespace nets
