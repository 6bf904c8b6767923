#include "nets/upsampled_conv.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace nets {

namespace {

// Channels are summed in lanes of this width (one AVX register), then the lanes in order.
constexpr int kLanes = 8;

// Output pixel (2i + a, 2j + b) of the upsampled 3x3 convolution reads the low-resolution
// rows i + a + ty - 1 (ty = 0, 1) and columns j + b + tx - 1 (tx = 0, 1): a 2x2 kernel per
// phase (a, b) whose weights are sums of the 3x3 ones, kernel row ky going to ty by
// kGroup[a][ty] (a = 0: {0}, {1, 2}; a = 1: {0, 1}, {2}). A tap whose low-resolution pixel
// lies outside the image is exactly the set of 3x3 taps that lie in the padding.
struct Group {
  int first, last;
};
constexpr Group kGroup[2][2] = {{{0, 0}, {1, 2}}, {{0, 1}, {2, 2}}};
constexpr int kPhaseTaps = 16;  // (a, b, ty, tx)

int phase_tap(int a, int b, int ty, int tx) {
  return ((a * 2 + b) * 2 + ty) * 2 + tx;
}

// cw[phase_tap][ch] = the sum of w[ky][kx][ch] over the 3x3 taps the 2x2 tap stands for.
void phase_weights(const float* w, int cin, float (*cw)[kMaxUpsampledCin]) {
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int ty = 0; ty < 2; ++ty)
        for (int tx = 0; tx < 2; ++tx) {
          float* out = cw[phase_tap(a, b, ty, tx)];
          std::fill(out, out + cin, 0.0f);
          for (int ky = kGroup[a][ty].first; ky <= kGroup[a][ty].last; ++ky)
            for (int kx = kGroup[b][tx].first; kx <= kGroup[b][tx].last; ++kx) {
              const float* wk = w + (ky * 3 + kx) * cin;
              for (int ch = 0; ch < cin; ++ch) out[ch] += wk[ch];
            }
        }
}

// sum over the taps and channels of wt[k][ch] * src[k][ch]: 8 lanes over taps and channel
// blocks, then the lanes in order.
float dot_taps(const float* const* src, const float* const* wt, int taps, int cin) {
  float lanes[kLanes] = {};
  int c0 = 0;
  for (; c0 + kLanes <= cin; c0 += kLanes)
    for (int k = 0; k < taps; ++k) {
      const float* s = src[k] + c0;
      const float* w = wt[k] + c0;
      for (int j = 0; j < kLanes; ++j) lanes[j] += w[j] * s[j];
    }
  for (int k = 0; k < taps; ++k)
    for (int j = 0; c0 + j < cin; ++j) lanes[j] += wt[k][c0 + j] * src[k][c0 + j];
  float sum = 0.0f;
  for (int j = 0; j < kLanes; ++j) sum += lanes[j];
  return sum;
}

// The images [i0, i1) of n cut into `parts` contiguous ranges.
void image_range(int n, int parts, int t, int* i0, int* i1) {
  *i0 = static_cast<int>(static_cast<std::int64_t>(t) * n / parts);
  *i1 = static_cast<int>(static_cast<std::int64_t>(t + 1) * n / parts);
}

}  // namespace

void check_upsampled(const Conv2d& c) {
  if (c.cout != 1 || c.k != 3 || c.stride != 1 || c.pad != 1 || c.hin % 2 != 0 || c.win % 2 != 0 ||
      c.hin < 2 || c.win < 2 || c.cin < 1 || c.cin > kMaxUpsampledCin)
    throw std::invalid_argument(
        "nets: an upsampled conv is 3x3, stride 1, pad 1, to 1 channel, on even sides, from "
        "1.." +
        std::to_string(kMaxUpsampledCin) + " channels");
}

void forward_upsampled(const Params& p, const Conv2d& c, const float* low, int n, float* y,
                       ThreadPool* pool) {
  check_upsampled(c);
  const int cin = c.cin, h = c.hin / 2, w = c.win / 2, W = c.wout;
  float cw[kPhaseTaps][kMaxUpsampledCin];
  phase_weights(value(p, c.w), cin, cw);
  const float bias = value(p, c.b)[0];
  const std::int64_t low_floats = in_size(c) / 4, out_floats = out_size(c);
  const int parts = std::max(1, std::min(pool_threads(pool), n));
  parallel_for(pool, parts, [&](int t, int) {
    int i0, i1;
    image_range(n, parts, t, &i0, &i1);
    for (int im = i0; im < i1; ++im) {
      const float* img = low + im * low_floats;
      float* out = y + im * out_floats;
      for (int i = 0; i < h; ++i)
        for (int j = 0; j < w; ++j)
          for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b) {
              const float* src[4];
              const float* wt[4];
              int taps = 0;
              for (int ty = 0; ty < 2; ++ty) {
                const int r = i + a + ty - 1;
                if (r < 0 || r >= h) continue;
                for (int tx = 0; tx < 2; ++tx) {
                  const int s = j + b + tx - 1;
                  if (s < 0 || s >= w) continue;
                  src[taps] = img + (r * w + s) * cin;
                  wt[taps] = cw[phase_tap(a, b, ty, tx)];
                  ++taps;
                }
              }
              out[(2 * i + a) * W + 2 * j + b] = bias + dot_taps(src, wt, taps, cin);
            }
    }
  });
}

void backward_upsampled(Params& p, const Conv2d& c, const float* low, const float* dy, int n,
                        float* dlow, ThreadPool* pool) {
  check_upsampled(c);
  const int cin = c.cin, h = c.hin / 2, w = c.win / 2, W = c.wout;
  float cw[kPhaseTaps][kMaxUpsampledCin];
  phase_weights(value(p, c.w), cin, cw);
  float dcw[kPhaseTaps][kMaxUpsampledCin];
  const std::int64_t low_floats = in_size(c) / 4, out_floats = out_size(c);
  const int parts = std::max(1, std::min(pool_threads(pool), n));
  float dbias = 0.0f;
  // tasks: the 16 phase taps' weight gradients, the bias, then the input gradient by images
  parallel_for(pool, kPhaseTaps + 1 + parts, [&](int t, int) {
    if (t < kPhaseTaps) {
      // dcw[tap][ch] = sum over images and the phase's output pixels of dy * source pixel
      const int a = t >> 3, b = (t >> 2) & 1, ty = (t >> 1) & 1, tx = t & 1;
      float* acc = dcw[t];
      std::fill(acc, acc + cin, 0.0f);
      for (int im = 0; im < n; ++im) {
        const float* img = low + im * low_floats;
        const float* d = dy + im * out_floats;
        for (int i = 0; i < h; ++i) {
          const int r = i + a + ty - 1;
          if (r < 0 || r >= h) continue;
          for (int j = 0; j < w; ++j) {
            const int s = j + b + tx - 1;
            if (s < 0 || s >= w) continue;
            const float g = d[(2 * i + a) * W + 2 * j + b];
            const float* src = img + (r * w + s) * cin;
            for (int ch = 0; ch < cin; ++ch) acc[ch] += g * src[ch];
          }
        }
      }
      return;
    }
    if (t == kPhaseTaps) {
      for (std::int64_t k = 0; k < n * out_floats; ++k) dbias += dy[k];
      return;
    }
    // dlow[r][s][ch] = sum over the phase taps that read (r, s) of dy[their output] * cw
    int i0, i1;
    image_range(n, parts, t - kPhaseTaps - 1, &i0, &i1);
    for (int im = i0; im < i1; ++im) {
      const float* d = dy + im * out_floats;
      float* out = dlow + im * low_floats;
      for (int r = 0; r < h; ++r)
        for (int s = 0; s < w; ++s) {
          float* o = out + (r * w + s) * cin;
          std::fill(o, o + cin, 0.0f);
          for (int k = 0; k < kPhaseTaps; ++k) {
            const int a = k >> 3, b = (k >> 2) & 1, ty = (k >> 1) & 1, tx = k & 1;
            const int i = r - a - ty + 1, j = s - b - tx + 1;
            if (i < 0 || i >= h || j < 0 || j >= w) continue;
            const float g = d[(2 * i + a) * W + 2 * j + b];
            const float* wt = cw[k];
            for (int ch = 0; ch < cin; ++ch) o[ch] += g * wt[ch];
          }
        }
    }
  });
  // back to the 3x3 weights, in one fixed order
  float* gw = grad(p, c.w);
  for (int k = 0; k < kPhaseTaps; ++k) {
    const int a = k >> 3, b = (k >> 2) & 1, ty = (k >> 1) & 1, tx = k & 1;
    for (int ky = kGroup[a][ty].first; ky <= kGroup[a][ty].last; ++ky)
      for (int kx = kGroup[b][tx].first; kx <= kGroup[b][tx].last; ++kx) {
        float* g = gw + (ky * 3 + kx) * cin;
        for (int ch = 0; ch < cin; ++ch) g[ch] += dcw[k][ch];
      }
  }
  grad(p, c.b)[0] += dbias;
}

}  // namespace nets
