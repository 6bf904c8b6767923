#include "nets/upsampled_conv.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace nets {

namespace {

float* alloc(arena::Arena& a, std::size_t n) {
  return LK_ALLOC(a, float, n);
}

// Output pixel (2i + a, 2j + b) reads the low-resolution rows i + a + ty - 1 (ty = 0, 1) and
// columns j + b + tx - 1 (tx = 0, 1): a 2x2 kernel per phase (a, b) whose weights are sums of
// the 3x3 ones, kernel row ky going to ty by kGroup[a][ty] (a = 0: {0}, {1, 2}; a = 1:
// {0, 1}, {2}). A tap whose low-resolution pixel lies outside the image is exactly the set
// of 3x3 taps that lie in the padding.
struct Group {
  int first, last;
};
constexpr Group kGroup[2][2] = {{{0, 0}, {1, 2}}, {{0, 1}, {2, 2}}};
constexpr int kPhases = 4;       // phase = a * 2 + b
constexpr int kTaps = 4;         // tap = ty * 2 + tx
constexpr int kLanes = 8;        // channels are summed in lanes of one AVX register
constexpr int kAllocs = 8;       // allocations per call, for the scratch estimate
constexpr int kAlignSlack = 16;  // floats an allocation may lose to alignment

// Floats of the phase weights (and of their gradient): [phase][out][tap][in].
std::size_t phase_floats(const Conv2d& c) {
  return static_cast<std::size_t>(kPhases) * c.cout * kTaps * c.cin;
}

// Calls f(offset in the phase weights, offset in the 3x3 weights) for every 3x3 tap that
// each phase tap sums, in one fixed order (rows of cin floats at both offsets).
template <class F>
void for_each_phase_member(const Conv2d& c, F&& f) {
  for (int ph = 0; ph < kPhases; ++ph)
    for (int o = 0; o < c.cout; ++o)
      for (int tap = 0; tap < kTaps; ++tap) {
        const Group gy = kGroup[ph >> 1][tap >> 1], gx = kGroup[ph & 1][tap & 1];
        const std::size_t at = ((static_cast<std::size_t>(ph) * c.cout + o) * kTaps + tap) * c.cin;
        for (int ky = gy.first; ky <= gy.last; ++ky)
          for (int kx = gx.first; kx <= gx.last; ++kx)
            f(at, ((static_cast<std::size_t>(o) * 3 + ky) * 3 + kx) * c.cin);
      }
}

void phase_weights(const Conv2d& c, const float* w, float* wp) {
  std::fill(wp, wp + phase_floats(c), 0.0f);
  for_each_phase_member(c, [&](std::size_t at, std::size_t from) {
    for (int ch = 0; ch < c.cin; ++ch) wp[at + ch] += w[from + ch];
  });
}

// gw [out][3][3][in] += the phase weights' gradient, in one fixed order.
void fold_phase_grads(const Conv2d& c, const float* dwp, float* gw) {
  for_each_phase_member(c, [&](std::size_t at, std::size_t to) {
    for (int ch = 0; ch < c.cin; ++ch) gw[to + ch] += dwp[at + ch];
  });
}

// The low-resolution pixel tap `tap` of phase `ph` reads at low position (i, j), or false.
inline bool tap_source(int i, int j, int ph, int tap, int h, int w, int* r, int* s) {
  *r = i + (ph >> 1) + (tap >> 1) - 1;
  *s = j + (ph & 1) + (tap & 1) - 1;
  return *r >= 0 && *r < h && *s >= 0 && *s < w;
}

// The images [i0, i1) of n cut into `parts` contiguous ranges.
void image_range(int n, int parts, int t, int* i0, int* i1) {
  *i0 = static_cast<int>(static_cast<std::int64_t>(t) * n / parts);
  *i1 = static_cast<int>(static_cast<std::int64_t>(t + 1) * n / parts);
}

void leaky(Act act, float* y, std::int64_t n) {
  if (act == Act::kLeaky) leaky_relu(y, n);
}

// ---- one output channel: a dot product per output pixel, no product call ----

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

void forward_one_channel(const Conv2d& c, const float* wp, float bias, const float* low, int n,
                         float* y, Act act, ThreadPool* pool) {
  const int cin = c.cin, h = c.hin / 2, w = c.win / 2, W = c.wout;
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
          for (int ph = 0; ph < kPhases; ++ph) {
            const float* src[kTaps];
            const float* wt[kTaps];
            int taps = 0;
            for (int tap = 0; tap < kTaps; ++tap) {
              int r, s;
              if (!tap_source(i, j, ph, tap, h, w, &r, &s)) continue;
              src[taps] = img + (r * w + s) * cin;
              wt[taps] = wp + (ph * kTaps + tap) * cin;
              ++taps;
            }
            out[(2 * i + (ph >> 1)) * W + 2 * j + (ph & 1)] = bias + dot_taps(src, wt, taps, cin);
          }
      leaky(act, out, out_floats);
    }
  });
}

void backward_one_channel(const Conv2d& c, const float* wp, const float* low, const float* dy,
                          int n, float* dlow, float* dwp, float* db, ThreadPool* pool) {
  const int cin = c.cin, h = c.hin / 2, w = c.win / 2, W = c.wout;
  const std::int64_t low_floats = in_size(c) / 4, out_floats = out_size(c);
  const int parts = std::max(1, std::min(pool_threads(pool), n));
  constexpr int kWeightTasks = kPhases * kTaps;
  // tasks: the 16 phase taps' weight gradients, the bias, then the input gradient by images
  parallel_for(pool, kWeightTasks + 1 + parts, [&](int t, int) {
    if (t < kWeightTasks) {
      // dwp[ph][tap][ch] = sum over images and the phase's output pixels of dy * source pixel
      const int ph = t / kTaps, tap = t % kTaps;
      float* acc = dwp + t * cin;
      for (int im = 0; im < n; ++im) {
        const float* img = low + im * low_floats;
        const float* d = dy + im * out_floats;
        for (int i = 0; i < h; ++i)
          for (int j = 0; j < w; ++j) {
            int r, s;
            if (!tap_source(i, j, ph, tap, h, w, &r, &s)) continue;
            const float g = d[(2 * i + (ph >> 1)) * W + 2 * j + (ph & 1)];
            const float* src = img + (r * w + s) * cin;
            for (int ch = 0; ch < cin; ++ch) acc[ch] += g * src[ch];
          }
      }
      return;
    }
    if (t == kWeightTasks) {
      float sum = 0.0f;
      for (std::int64_t k = 0; k < n * out_floats; ++k) sum += dy[k];
      db[0] += sum;
      return;
    }
    // dlow[r][s][ch] = sum over the phase taps that read (r, s) of dy[their output] * weights
    int i0, i1;
    image_range(n, parts, t - kWeightTasks - 1, &i0, &i1);
    for (int im = i0; im < i1; ++im) {
      const float* d = dy + im * out_floats;
      float* out = dlow + im * low_floats;
      for (int r = 0; r < h; ++r)
        for (int s = 0; s < w; ++s) {
          float* o = out + (r * w + s) * cin;
          std::fill(o, o + cin, 0.0f);
          for (int k = 0; k < kWeightTasks; ++k) {
            const int ph = k / kTaps, tap = k % kTaps;
            const int i = r - (ph >> 1) - (tap >> 1) + 1, j = s - (ph & 1) - (tap & 1) + 1;
            if (i < 0 || i >= h || j < 0 || j >= w) continue;
            const float g = d[(2 * i + (ph >> 1)) * W + 2 * j + (ph & 1)];
            const float* wt = wp + k * cin;
            for (int ch = 0; ch < cin; ++ch) o[ch] += g * wt[ch];
          }
        }
    }
  });
}

// ---- several output channels: per phase, 2x2 columns of the low-resolution image ----

// Images per chunk so that a phase's columns stay under kConvColumnFloats.
int images_per_chunk(const Conv2d& c) {
  const std::int64_t per = static_cast<std::int64_t>(c.hin / 2) * (c.win / 2) * kTaps * c.cin;
  return static_cast<int>(
      std::max<std::int64_t>(1, static_cast<std::int64_t>(kConvColumnFloats) / per));
}

// Column row `row` of a chunk stands for image im, low-resolution pixel (i, j).
struct LowPixel {
  std::int64_t im;
  int i, j;
};
inline LowPixel low_pixel(const Conv2d& c, std::int64_t row) {
  const int w = c.win / 2;
  const std::int64_t pos = static_cast<std::int64_t>(c.hin / 2) * w;
  return {row / pos, static_cast<int>((row % pos) / w), static_cast<int>(row % w)};
}

// Column rows [r0, r1) of phase ph over images of h x w low-resolution pixels: row
// (image, i, j) holds the 4 taps' source pixels (0 outside), kTaps * cin floats.
void phase_cols(const Conv2d& c, const float* low, int ph, std::int64_t r0, std::int64_t r1,
                float* cols) {
  const int cin = c.cin, h = c.hin / 2, w = c.win / 2;
  const std::int64_t pos = static_cast<std::int64_t>(h) * w, row_len = kTaps * cin;
  for (std::int64_t row = r0; row < r1; ++row) {
    const LowPixel q = low_pixel(c, row);
    const float* img = low + q.im * pos * cin;
    float* out = cols + row * row_len;
    for (int tap = 0; tap < kTaps; ++tap) {
      int r, s;
      if (tap_source(q.i, q.j, ph, tap, h, w, &r, &s))
        std::memcpy(out + tap * cin, img + (r * w + s) * cin, sizeof(float) * cin);
      else
        std::memset(out + tap * cin, 0, sizeof(float) * cin);
    }
  }
}

// The output pixel of phase ph that column row `row` stands for, as a row of y [.., cout].
inline std::int64_t output_row(const Conv2d& c, int ph, std::int64_t row) {
  const LowPixel q = low_pixel(c, row);
  return (q.im * c.hout + 2 * q.i + (ph >> 1)) * c.wout + 2 * q.j + (ph & 1);
}

void forward_phases(const Conv2d& c, const float* wp, const float* bias, const float* low, int n,
                    float* y, Act act, arena::Arena& scratch, ThreadPool* pool) {
  const int k = kTaps * c.cin, cout = c.cout;
  const int chunk = std::min(images_per_chunk(c), n);
  const std::int64_t pos = static_cast<std::int64_t>(c.hin / 2) * (c.win / 2);
  float* cols = alloc(scratch, static_cast<std::size_t>(chunk) * pos * k);
  float* yp = alloc(scratch, static_cast<std::size_t>(chunk) * pos * cout);
  for (int i0 = 0; i0 < n; i0 += chunk) {
    const int cn = std::min(chunk, n - i0);
    const float* lowc = low + i0 * (in_size(c) / 4);
    float* yc = y + i0 * out_size(c);
    for (int ph = 0; ph < kPhases; ++ph) {
      const float* wph = wp + static_cast<std::size_t>(ph) * cout * k;
      const RowSplit s = split_rows(cn * pos, static_cast<double>(k) * cout, pool_threads(pool));
      // each task builds its rows' columns, multiplies them and puts its outputs in place
      parallel_for(pool, s.tasks(), [&](int t, int) {
        std::int64_t r0, r1;
        s.range(t, &r0, &r1);
        phase_cols(c, lowc, ph, r0, r1, cols);
        for (std::int64_t r = r0; r < r1; ++r)
          std::memcpy(yp + r * cout, bias, sizeof(float) * cout);
        gemm_xwt_rows(cols, wph, yp, k, cout, r0, r1, true);
        leaky(act, yp + r0 * cout, (r1 - r0) * cout);
        for (std::int64_t r = r0; r < r1; ++r)
          std::memcpy(yc + output_row(c, ph, r) * cout, yp + r * cout, sizeof(float) * cout);
      });
    }
  }
}

void backward_phases(const Conv2d& c, const float* wp, const float* low, const float* dy, int n,
                     float* dlow, float* dwp, float* db, arena::Arena& scratch, ThreadPool* pool) {
  const int k = kTaps * c.cin, cout = c.cout, cin = c.cin, h = c.hin / 2, w = c.win / 2;
  const int threads = pool_threads(pool);
  const int chunk = std::min(images_per_chunk(c), n);
  const std::int64_t pos = static_cast<std::int64_t>(h) * w, low_floats = in_size(c) / 4;
  float* cols = alloc(scratch, static_cast<std::size_t>(chunk) * pos * k);
  float* dcols = alloc(scratch, static_cast<std::size_t>(chunk) * pos * k);
  float* dyp = alloc(scratch, static_cast<std::size_t>(chunk) * pos * cout);
  std::memset(dlow, 0, sizeof(float) * n * low_floats);
  for (int i0 = 0; i0 < n; i0 += chunk) {
    const int cn = std::min(chunk, n - i0);
    const std::int64_t rows = cn * pos;
    const float* lowc = low + i0 * low_floats;
    const float* dyc = dy + i0 * out_size(c);
    float* dlowc = dlow + i0 * low_floats;
    for (int ph = 0; ph < kPhases; ++ph) {
      const float* wph = wp + static_cast<std::size_t>(ph) * cout * k;
      float* dwph = dwp + static_cast<std::size_t>(ph) * cout * k;
      const RowSplit sc = split_rows(rows, static_cast<double>(k) * cout, threads);
      parallel_for(pool, sc.tasks(), [&](int t, int) {
        std::int64_t r0, r1;
        sc.range(t, &r0, &r1);
        phase_cols(c, lowc, ph, r0, r1, cols);
        for (std::int64_t r = r0; r < r1; ++r)
          std::memcpy(dyp + r * cout, dyc + output_row(c, ph, r) * cout, sizeof(float) * cout);
      });
      // weight gradient by its rows, bias gradient as one task, column gradient by its rows
      const RowSplit sw = split_rows(cout, static_cast<double>(rows) * k, threads, kMinGradRows);
      const RowSplit sx = split_rows(rows, static_cast<double>(cout) * k, threads);
      const int nw = sw.tasks();
      parallel_for(pool, nw + 1 + sx.tasks(), [&](int t, int) {
        std::int64_t r0, r1;
        if (t < nw) {
          sw.range(t, &r0, &r1);
          gemm_dytx_rows(dyp, cols, dwph, rows, cout, k, r0, r1);
        } else if (t == nw) {
          sum_rows(dyp, rows, cout, db);
        } else {
          sx.range(t - nw - 1, &r0, &r1);
          gemm_dyw_rows(dyp, wph, dcols, cout, k, r0, r1, false);
        }
      });
      // the columns' gradient into the low-resolution pixels, image by image
      const int parts = std::max(1, std::min(threads, cn));
      parallel_for(pool, parts, [&](int t, int) {
        int a0, a1;
        image_range(cn, parts, t, &a0, &a1);
        for (std::int64_t row = a0 * pos; row < a1 * pos; ++row) {
          const LowPixel q = low_pixel(c, row);
          float* img = dlowc + q.im * low_floats;
          const float* src = dcols + row * k;
          for (int tap = 0; tap < kTaps; ++tap) {
            int r, s;
            if (!tap_source(q.i, q.j, ph, tap, h, w, &r, &s)) continue;
            float* d = img + (r * w + s) * cin;
            const float* g = src + tap * cin;
            for (int ch = 0; ch < cin; ++ch) d[ch] += g[ch];
          }
        }
      });
    }
  }
}

}  // namespace

void check_upsampled(const Conv2d& c) {
  if (c.cout < 1 || c.k != 3 || c.stride != 1 || c.pad != 1 || c.hin % 2 != 0 || c.win % 2 != 0 ||
      c.hin < 2 || c.win < 2 || c.cin < 1 || c.cin > kMaxUpsampledCin)
    throw std::invalid_argument(
        "nets: an upsampled conv is 3x3, stride 1, pad 1, on even sides, from 1.." +
        std::to_string(kMaxUpsampledCin) + " channels");
}

std::size_t upsampled_scratch_floats(const Conv2d& c, int n) {
  std::size_t f = 2 * phase_floats(c) + kAllocs * kAlignSlack;
  if (c.cout > 1) {
    const std::size_t rows =
        static_cast<std::size_t>(std::min(images_per_chunk(c), n)) * (c.hin / 2) * (c.win / 2);
    f += rows * (2 * kTaps * c.cin + c.cout);
  }
  return f;
}

void forward_upsampled(const Params& p, const Conv2d& c, const float* low, int n, float* y,
                       arena::Arena& scratch, Act act, ThreadPool* pool) {
  check_upsampled(c);
  arena::Mark mark(scratch);
  float* wp = alloc(scratch, phase_floats(c));
  phase_weights(c, value(p, c.w), wp);
  if (c.cout == 1)
    forward_one_channel(c, wp, value(p, c.b)[0], low, n, y, act, pool);
  else
    forward_phases(c, wp, value(p, c.b), low, n, y, act, scratch, pool);
}

void backward_upsampled(Params& p, const Conv2d& c, const float* low, const float* dy, int n,
                        float* dlow, arena::Arena& scratch, ThreadPool* pool) {
  check_upsampled(c);
  arena::Mark mark(scratch);
  float* wp = alloc(scratch, phase_floats(c));
  phase_weights(c, value(p, c.w), wp);
  float* dwp = LK_ALLOC_ZEROED(scratch, float, phase_floats(c));
  if (c.cout == 1)
    backward_one_channel(c, wp, low, dy, n, dlow, dwp, grad(p, c.b), pool);
  else
    backward_phases(c, wp, low, dy, n, dlow, dwp, grad(p, c.b), scratch, pool);
  fold_phase_grads(c, dwp, grad(p, c.w));
}

}  // namespace nets
