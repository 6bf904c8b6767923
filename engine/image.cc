#include "engine/image.h"

#include "arena/arena.h"
#include "engine/raster.h"

namespace engine {
namespace {

// Rounded division by the area `total` (<= 2^20) as a multiply and shift:
// q = (n * ceil(2^48 / total)) >> 48 equals floor(n / total) for every n < 256 * total
// (the multiplier's excess e < total gives n * e < 2^48, less than one step of n / total),
// and n * magic < 2^57 fits in 64 bits.
constexpr int kMagicShift = 48;

// One output row of the horizontal pass with a fixed tap count (kTaps = 0: taps at run time).
template <int kTaps>
void horizontal(const std::uint32_t* acc, const std::uint16_t* first, const std::uint32_t* weight,
                int dw, int taps, std::uint32_t total, std::uint64_t magic, std::uint8_t* out) {
  const int n = kTaps > 0 ? kTaps : taps;
  for (int k = 0; k < dw; ++k) {
    const std::uint32_t* a = acc + first[k];
    const std::uint32_t* wp = weight + k * n;
    std::uint32_t sum = 0;
    for (int t = 0; t < n; ++t) sum += wp[t] * a[t];
    out[k] = static_cast<std::uint8_t>(((sum + total / 2) * magic) >> kMagicShift);
  }
}

// The usual tap counts unrolled (indices 1..6), any other through the run-time loop (0).
using HorizontalPass = void (*)(const std::uint32_t*, const std::uint16_t*, const std::uint32_t*,
                                int, int, std::uint32_t, std::uint64_t, std::uint8_t*);
constexpr HorizontalPass kHorizontalPasses[] = {horizontal<0>, horizontal<1>, horizontal<2>,
                                                horizontal<3>, horizontal<4>, horizontal<5>,
                                                horizontal<6>};
constexpr int kUnrolledTaps = 6;

}  // namespace

void gray_from_rgb(const std::uint8_t* rgb, int n, std::uint8_t* gray) {
  for (int i = 0; i < n; ++i) gray[i] = luma_bt601(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
}

void resize_area(const std::uint8_t* src, int stride, Rect r, std::uint8_t* dst, int dw, int dh) {
  if (r.w <= 0 || r.h <= 0 || dw <= 0 || dh <= 0 || r.w > kMaxImageSide || r.h > kMaxImageSide ||
      dw > kMaxImageSide || dh > kMaxImageSide)
    arena::throw_capacity("resize_area: kMaxImageSide", kMaxImageSide);
  // In units where a source pixel is dw (x) / dh (y) long and a destination pixel r.w / r.h,
  // destination pixel i covers [i*S, (i+1)*S) and source pixel j covers [j*D, (j+1)*D).
  const std::uint32_t total = static_cast<std::uint32_t>(r.w) * static_cast<std::uint32_t>(r.h);
  // horizontal taps, the same for every output row: computed once per call. Output k reads
  // source columns first[k] .. first[k] + taps - 1 with weights weight[k * taps ..]; every
  // output gets the same number of taps (the largest needed, zero weights past its own
  // coverage), so the inner loop has one trip count. taps <= r.w / dw + 2, so all the
  // weights fit in r.w + 2 * dw entries and the columns read stay below r.w + taps.
  static constexpr int kMaxTapsTotal = 3 * kMaxImageSide;
  std::uint16_t first[kMaxImageSide];
  std::uint32_t weight[kMaxTapsTotal];
  std::uint32_t acc[2 * kMaxImageSide + 2];
  int taps = 1;
  for (int k = 0; k < dw; ++k) {
    const int l = k * r.w, h = (k + 1) * r.w;
    const int n = (h - 1) / dw - l / dw + 1;
    if (n > taps) taps = n;
  }
  for (int k = 0; k < dw; ++k) {
    const int l = k * r.w, h = (k + 1) * r.w;
    const int q0 = l / dw, q1 = (h - 1) / dw;
    first[k] = static_cast<std::uint16_t>(q0);
    for (int t = 0; t < taps; ++t) {
      const int q = q0 + t;
      const int a = q * dw > l ? q * dw : l;
      const int b = (q + 1) * dw < h ? (q + 1) * dw : h;
      weight[k * taps + t] = q <= q1 ? static_cast<std::uint32_t>(b - a) : 0;
    }
  }
  for (int x = r.w; x < r.w + taps; ++x) acc[x] = 0;  // read with zero weights only
  const std::uint64_t magic = ((std::uint64_t{1} << kMagicShift) + total - 1) / total;
  const HorizontalPass row_pass = kHorizontalPasses[taps <= kUnrolledTaps ? taps : 0];
  for (int i = 0; i < dh; ++i) {
    // vertical pass: weighted sum of the covered source rows, across the whole width
    const int lo = i * r.h, hi = (i + 1) * r.h;
    const int j0 = lo / dh, j1 = (hi - 1) / dh;
    for (int x = 0; x < r.w; ++x) acc[x] = 0;
    for (int j = j0; j <= j1; ++j) {
      const int a = j * dh > lo ? j * dh : lo;
      const int b = (j + 1) * dh < hi ? (j + 1) * dh : hi;
      const std::uint32_t w = static_cast<std::uint32_t>(b - a);
      const std::uint8_t* row = src + static_cast<long>(r.y + j) * stride + r.x;
      for (int x = 0; x < r.w; ++x) acc[x] += w * row[x];
    }
    // horizontal pass
    std::uint8_t* out = dst + static_cast<long>(i) * dw;
    row_pass(acc, first, weight, dw, taps, total, magic, out);
  }
}

}  // namespace engine
