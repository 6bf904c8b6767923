#include "engine/image.h"

#include "arena/arena.h"
#include "engine/raster.h"

namespace engine {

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
  std::uint32_t acc[kMaxImageSide];
  // horizontal taps, the same for every output row: computed once per call.
  // Output k reads source columns first[k] .. first[k] + count[k] - 1 with the next
  // count[k] entries of `weight`; in all at most r.w + dw - 1 taps.
  static constexpr int kMaxTapsTotal = 2 * kMaxImageSide;
  std::uint16_t first[kMaxImageSide], count[kMaxImageSide];
  std::uint32_t weight[kMaxTapsTotal];
  int nw = 0;
  for (int k = 0; k < dw; ++k) {
    const int l = k * r.w, h = (k + 1) * r.w;
    const int q0 = l / dw, q1 = (h - 1) / dw;
    first[k] = static_cast<std::uint16_t>(q0);
    count[k] = static_cast<std::uint16_t>(q1 - q0 + 1);
    for (int q = q0; q <= q1; ++q) {
      const int a = q * dw > l ? q * dw : l;
      const int b = (q + 1) * dw < h ? (q + 1) * dw : h;
      weight[nw++] = static_cast<std::uint32_t>(b - a);
    }
  }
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
    const std::uint32_t* wp = weight;
    for (int k = 0; k < dw; ++k) {
      const std::uint32_t* a = acc + first[k];
      std::uint32_t sum = 0;
      for (int q = 0; q < count[k]; ++q) sum += wp[q] * a[q];
      wp += count[k];
      out[k] = static_cast<std::uint8_t>((sum + total / 2) / total);
    }
  }
}

}  // namespace engine
