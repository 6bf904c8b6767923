// Exact coverage spans of one fixed-point triangle (included by engine/raster.h).
//
// Pixel (x, y) is covered iff every edge function E(p) = dx*(py - ya) - dy*(px - xa),
// evaluated at the pixel centre in fixed point, is > 0, or == 0 on a top or left edge
// (the top-left rule). Each row's covered interval is solved from the three edge
// inequalities directly; a double estimate of the bound is corrected with exact int64
// checks, so the span is the same set the per-pixel test would give, on any machine.
#pragma once

#include <cstdint>

namespace engine {
namespace raster_detail {

struct Edge {
  std::int64_t k;     // E at (x = 0) of the current row, plus the top-left bias
  std::int64_t a;     // dE/dx per pixel
  std::int64_t step;  // dE per row
  double inv_a;       // 1 / a, for the bound estimate (0 if a == 0)
};

inline Edge make_edge(std::int64_t xa, std::int64_t ya, std::int64_t xb, std::int64_t yb,
                      std::int64_t py0) {
  constexpr std::int64_t kOne = std::int64_t{1} << kSubpixelBits;
  constexpr std::int64_t kHalf = kOne / 2;
  const std::int64_t dx = xb - xa, dy = yb - ya;
  const bool top_left = dy < 0 || (dy == 0 && dx > 0);
  Edge e;
  e.a = -dy * kOne;
  e.k = dx * (py0 - ya) - dy * (kHalf - xa) + (top_left ? 0 : -1);
  e.step = dx * kOne;
  e.inv_a = e.a != 0 ? 1.0 / static_cast<double>(e.a) : 0.0;
  return e;
}

// Narrows [lo, hi] to the x with k + a*x >= 0.
inline void clip_span(const Edge& e, int& lo, int& hi) {
  if (e.a == 0) {
    if (e.k < 0) hi = lo - 1;
    return;
  }
  const double est = -static_cast<double>(e.k) * e.inv_a;
  if (e.a > 0) {  // x >= -k / a
    double c = est < lo ? lo : (est > hi + 1 ? hi + 1 : est);
    int x = static_cast<int>(c);
    if (x < lo) x = lo;
    while (x > lo && e.k + e.a * (x - 1) >= 0) --x;
    while (x <= hi && e.k + e.a * x < 0) ++x;
    lo = x;
  } else {  // x <= -k / a  (a < 0)
    double c = est < lo - 1 ? lo - 1 : (est > hi ? hi : est);
    int x = static_cast<int>(c);
    if (c < 0 && x > c) --x;  // truncation toward zero -> floor
    while (x < hi && e.k + e.a * (x + 1) >= 0) ++x;
    while (x >= lo && e.k + e.a * x < 0) --x;
    hi = x;
  }
}

inline std::int64_t floor_div(std::int64_t a, std::int64_t b) {  // b > 0
  std::int64_t q = a / b;
  if ((a % b) != 0 && a < 0) --q;
  return q;
}

}  // namespace raster_detail

template <class SpanFn>
bool raster_spans(const std::int32_t xs[3], const std::int32_t ys[3], int width, int height,
                  SpanFn&& span) {
  using raster_detail::Edge;
  constexpr std::int64_t kOne = std::int64_t{1} << kSubpixelBits;
  constexpr std::int64_t kHalf = kOne / 2;
  std::int64_t x0 = xs[0], y0 = ys[0], x1 = xs[1], y1 = ys[1], x2 = xs[2], y2 = ys[2];
  const std::int64_t area2 = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0);
  if (area2 == 0) return false;
  if (area2 < 0) {  // make the interior the positive side of every edge
    std::int64_t t = x1;
    x1 = x2, x2 = t;
    t = y1;
    y1 = y2, y2 = t;
  }
  // pixel-centre bounding box: centres c = p*kOne + kHalf within [min, max]
  const std::int64_t minx = x0 < x1 ? (x0 < x2 ? x0 : x2) : (x1 < x2 ? x1 : x2);
  const std::int64_t maxx = x0 > x1 ? (x0 > x2 ? x0 : x2) : (x1 > x2 ? x1 : x2);
  const std::int64_t miny = y0 < y1 ? (y0 < y2 ? y0 : y2) : (y1 < y2 ? y1 : y2);
  const std::int64_t maxy = y0 > y1 ? (y0 > y2 ? y0 : y2) : (y1 > y2 ? y1 : y2);
  std::int64_t bx0 = -raster_detail::floor_div(-(minx - kHalf), kOne);  // ceil
  std::int64_t bx1 = raster_detail::floor_div(maxx - kHalf, kOne);
  std::int64_t by0 = -raster_detail::floor_div(-(miny - kHalf), kOne);
  std::int64_t by1 = raster_detail::floor_div(maxy - kHalf, kOne);
  if (bx0 < 0) bx0 = 0;
  if (by0 < 0) by0 = 0;
  if (bx1 > width - 1) bx1 = width - 1;
  if (by1 > height - 1) by1 = height - 1;
  if (bx0 > bx1 || by0 > by1) return true;
  const std::int64_t py0 = by0 * kOne + kHalf;
  Edge e0 = raster_detail::make_edge(x0, y0, x1, y1, py0);
  Edge e1 = raster_detail::make_edge(x1, y1, x2, y2, py0);
  Edge e2 = raster_detail::make_edge(x2, y2, x0, y0, py0);
  for (int y = static_cast<int>(by0); y <= static_cast<int>(by1); ++y) {
    int lo = static_cast<int>(bx0), hi = static_cast<int>(bx1);
    raster_detail::clip_span(e0, lo, hi);
    raster_detail::clip_span(e1, lo, hi);
    raster_detail::clip_span(e2, lo, hi);
    if (lo <= hi) span(y, lo, hi);
    e0.k += e0.step;
    e1.k += e1.step;
    e2.k += e2.step;
  }
  return true;
}

}  // namespace engine
