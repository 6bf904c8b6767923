// The convolutions' weight and input gradients without columns (nets/direct_conv.h).
#include <immintrin.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstring>

#include "nets/direct_conv.h"
#include "nets/im2col.h"

namespace nets {

namespace {

// Eigen's tile: 24 taps (three packets) by 4 channels (the weight gradient's right-hand
// columns) or by 4 rows (the input gradient's).
constexpr int kPanelTaps = 24;
constexpr int kChannelsAtOnce = 4;
constexpr int kRowsAtOnce = 4;
// Rows per kc block: Eigen's kc is at most 288 at the pinned cache sizes.
constexpr std::int64_t kMaxBlockRows = 512;
constexpr int kMaxTaps = 512;

int taps_of(const Conv2d& c) {
  return c.k * c.k * c.cin;
}

// Eigen's depth block for this product: X^T (taps x rows) times dY (rows x channels).
void blocking(const Conv2d& c, std::int64_t rows, std::int64_t channels, Eigen::Index* kc,
              Eigen::Index* mc, Eigen::Index* nc) {
  *kc = rows;
  *mc = taps_of(c);
  *nc = channels;
  Eigen::internal::computeProductBlockingSizes<float, float, 1>(*kc, *mc, *nc, Eigen::Index{1});
}

// gw[o][t0 + 8p ..] += the accumulators of P packets of taps for channels o .. o + 3, over
// the block's rows: acc = fma(x, dy, acc) per row in order, from +0.
template <int P>
void panel(const float* const* window, const int* packet_offset, const float* dy, int cout,
           std::int64_t k0, std::int64_t kb, int o, float* gw_panel, int taps) {
  __m256 acc[kChannelsAtOnce][P];
  for (auto& row : acc)
    for (__m256& a : row) a = _mm256_setzero_ps();
  for (std::int64_t i = 0; i < kb; ++i) {
    __m256 xv[P];
    for (int p = 0; p < P; ++p) xv[p] = _mm256_loadu_ps(window[i] + packet_offset[p]);
    const float* d = dy + (k0 + i) * cout + o;
    for (int j = 0; j < kChannelsAtOnce; ++j) {
      const __m256 dv = _mm256_broadcast_ss(d + j);
      for (int p = 0; p < P; ++p) acc[j][p] = _mm256_fmadd_ps(xv[p], dv, acc[j][p]);
    }
  }
  for (int j = 0; j < kChannelsAtOnce; ++j)
    for (int p = 0; p < P; ++p) {
      float* g = gw_panel + static_cast<std::int64_t>(o + j) * taps + 8 * p;
      _mm256_storeu_ps(g, _mm256_add_ps(_mm256_loadu_ps(g), acc[j][p]));
    }
}

// R rows' column values for P packets of taps from t0: each an accumulator from +0 adding
// w * dy per channel in order (w points at tap t0 of channel 0's row).
template <int R, int P>
void column_values(const float* dy, int cout, const float* w, int taps, float (*vals)[kMaxTaps],
                   int t0) {
  __m256 acc[R][P];
  for (auto& row : acc)
    for (__m256& a : row) a = _mm256_setzero_ps();
  for (int o = 0; o < cout; ++o) {
    __m256 wv[P];
    for (int p = 0; p < P; ++p) wv[p] = _mm256_loadu_ps(w + o * taps + 8 * p);
    for (int j = 0; j < R; ++j) {
      const __m256 d = _mm256_broadcast_ss(dy + j * cout + o);
      for (int p = 0; p < P; ++p) acc[j][p] = _mm256_fmadd_ps(wv[p], d, acc[j][p]);
    }
  }
  for (int j = 0; j < R; ++j)
    for (int p = 0; p < P; ++p) _mm256_storeu_ps(vals[j] + t0 + 8 * p, acc[j][p]);
}

}  // namespace

bool direct_weight_grad_applies(const Conv2d& c) {
  const int taps = taps_of(c);
  return direct_conv_enabled() && (c.cout == 16 || c.cout == 32) && (c.k * c.cin) % 8 == 0 &&
         taps <= kMaxTaps && (taps % kPanelTaps == 0 || taps % kPanelTaps == 16);
}

bool direct_weight_grad_call_fits(const Conv2d& c, std::int64_t rows, std::int64_t channels) {
  if (rows < 1 || channels % kChannelsAtOnce != 0) return false;
  Eigen::Index kc, mc, nc;
  blocking(c, rows, channels, &kc, &mc, &nc);
  const int taps = taps_of(c);
  return kc <= kMaxBlockRows && (mc >= taps || mc % kPanelTaps == 0) &&
         (nc >= channels || nc % kChannelsAtOnce == 0);
}

void direct_weight_grad(const Conv2d& c, const float* x, const float* dy, std::int64_t rows,
                        std::int64_t o0, std::int64_t o1, float* gw) {
  const Conv2d g = c.pad > 0 ? unpadded(c) : c;  // x holds padded copies then
  const int taps = taps_of(c);
  Eigen::Index kc, mc, nc;
  blocking(c, rows, o1 - o0, &kc, &mc, &nc);
  int offset[kMaxTaps];
  tap_offsets(g, offset);
  const float* window[kMaxBlockRows];
  ConvPosition at = conv_position(g, 0);
  for (std::int64_t k0 = 0; k0 < rows; k0 += kc) {
    const std::int64_t kb = std::min<std::int64_t>(kc, rows - k0);
    for (std::int64_t i = 0; i < kb; ++i, next_position(g, at)) window[i] = window_start(g, x, at);
    for (int t0 = 0; t0 < taps; t0 += kPanelTaps) {
      const int packet_offset[3] = {offset[t0], offset[t0 + 8],
                                    t0 + 16 < taps ? offset[t0 + 16] : 0};
      for (std::int64_t o = o0; o < o1; o += kChannelsAtOnce) {
        if (taps - t0 >= kPanelTaps)
          panel<3>(window, packet_offset, dy, c.cout, k0, kb, static_cast<int>(o), gw + t0, taps);
        else
          panel<2>(window, packet_offset, dy, c.cout, k0, kb, static_cast<int>(o), gw + t0, taps);
      }
    }
  }
}

bool direct_input_grad_applies(const Conv2d& c) {
  const int taps = taps_of(c);
  return direct_conv_enabled() && (c.cout == 16 || c.cout == 32) && taps <= kMaxTaps &&
         (taps % kPanelTaps == 0 || taps % kPanelTaps == 16);
}

bool direct_input_grad_call_fits(const Conv2d& c, std::int64_t rows) {
  if (rows < 2) return false;  // Eigen: a matrix-vector product
  // as Eigen's blocking for dX = dY W: kc over the channels, mc over the taps
  Eigen::Index kc = c.cout, mc = taps_of(c), nc = rows;
  Eigen::internal::computeProductBlockingSizes<float, float, 1>(kc, mc, nc, Eigen::Index{1});
  return kc == c.cout && (mc >= taps_of(c) || mc % kPanelTaps == 0);
}

void direct_input_grad(const Conv2d& c, const float* dy, const float* w, std::int64_t i0,
                       std::int64_t i1, float* dx) {
  const int taps = taps_of(c);
  const std::int64_t pos = static_cast<std::int64_t>(c.hout) * c.wout;
  for (std::int64_t i = i0; i < i1; ++i)
    std::memset(dx + i * in_size(c), 0, sizeof(float) * in_size(c));
  alignas(32) float vals[kRowsAtOnce][kMaxTaps];
  ConvPosition at = conv_position(c, i0 * pos);
  for (std::int64_t r = i0 * pos; r < i1 * pos; r += kRowsAtOnce) {
    const int rows = static_cast<int>(std::min<std::int64_t>(kRowsAtOnce, i1 * pos - r));
    for (int t0 = 0; t0 < taps; t0 += kPanelTaps) {
      const bool whole = taps - t0 >= kPanelTaps;
      if (rows == kRowsAtOnce && whole) {
        column_values<kRowsAtOnce, 3>(dy + r * c.cout, c.cout, w + t0, taps, vals, t0);
      } else if (rows == kRowsAtOnce) {
        column_values<kRowsAtOnce, 2>(dy + r * c.cout, c.cout, w + t0, taps, vals, t0);
      } else {
        for (int j = 0; j < rows; ++j) {
          if (whole)
            column_values<1, 3>(dy + (r + j) * c.cout, c.cout, w + t0, taps, vals + j, t0);
          else
            column_values<1, 2>(dy + (r + j) * c.cout, c.cout, w + t0, taps, vals + j, t0);
        }
      }
    }
    for (int j = 0; j < rows; ++j, next_position(c, at))
      col2im_row(c, vals[j], at.oy, at.ox, dx + at.image * in_size(c));
  }
}

}  // namespace nets
