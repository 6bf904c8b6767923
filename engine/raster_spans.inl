// Exact coverage spans of one fixed-point triangle (included by engine/raster.h).
//
// Pixel (x, y) is covered iff every edge function E(p) = dx*(py - ya) - dy*(px - xa),
// evaluated at the pixel centre in fixed point, is > 0, or == 0 on a top or left edge
// (the top-left rule). Along a row E is k + a*x, so each edge bounds the row's span by
// ceil(-k/a) (a > 0) or floor(-k/a) (a < 0). Those bounds are stepped from row to row as
// an exact integer quotient and remainder (k changes by a constant per row), so the span
// is the same set the per-pixel test would give, on any machine, for a few adds per edge.
#pragma once

#include <cmath>
#include <cstdint>

namespace engine {
namespace raster_detail {

inline std::int64_t floor_div(std::int64_t a, std::int64_t b) {  // b > 0
  std::int64_t q = a / b;
  if ((a % b) != 0 && a < 0) --q;
  return q;
}

// q = floor(n / d), m = n - q*d (0 <= m < d) for d > 0 and |n| < 2^53: a double quotient
// (exact operands, correctly rounded) corrected by exact integer checks, so no int64
// division per edge.
inline void floor_divmod(std::int64_t n, std::int64_t d, std::int64_t& q, std::int64_t& m) {
  q = static_cast<std::int64_t>(std::floor(static_cast<double>(n) / static_cast<double>(d)));
  m = n - q * d;
  while (m < 0) m += d, --q;
  while (m >= d) m -= d, ++q;
}

// One edge's bound on the span, stepped exactly from row to row.
struct Edge {
  // kind > 0: x >= ceil(-k/a); kind < 0: x <= floor(k/-a); kind 0 (a == 0): the row is
  // empty when k < 0. q, m: floor quotient and remainder (0 <= m < den) of the bound's
  // numerator (for kind 0, q is k itself); dq, dm: their change per row.
  int kind;
  std::int64_t q, m, den, dq, dm;
};

inline Edge make_edge(std::int64_t xa, std::int64_t ya, std::int64_t xb, std::int64_t yb,
                      std::int64_t py0) {
  constexpr std::int64_t kOne = std::int64_t{1} << kSubpixelBits;
  constexpr std::int64_t kHalf = kOne / 2;
  const std::int64_t dx = xb - xa, dy = yb - ya;
  const bool top_left = dy < 0 || (dy == 0 && dx > 0);
  const std::int64_t a = -dy * kOne;  // dE/dx per pixel
  const std::int64_t k = dx * (py0 - ya) - dy * (kHalf - xa) + (top_left ? 0 : -1);
  const std::int64_t step = dx * kOne;  // dE per row
  Edge e;
  if (a == 0) {
    e.kind = 0;
    e.q = k, e.dq = step, e.m = e.dm = 0, e.den = 1;
    return e;
  }
  // numerator n over den > 0: -k / a for a > 0, k / -a for a < 0
  e.kind = a > 0 ? 1 : -1;
  e.den = a > 0 ? a : -a;
  const std::int64_t n = a > 0 ? -k : k, dn = a > 0 ? -step : step;
  floor_divmod(n, e.den, e.q, e.m);
  floor_divmod(dn, e.den, e.dq, e.dm);
  return e;
}

// Narrows [lo, hi] to the x with k + a*x >= 0 on the current row.
inline void clip_span(const Edge& e, std::int64_t& lo, std::int64_t& hi) {
  if (e.kind > 0) {
    const std::int64_t x = e.q + (e.m != 0 ? 1 : 0);  // ceil
    if (x > lo) lo = x;
  } else if (e.kind < 0) {
    if (e.q < hi) hi = e.q;
  } else if (e.q < 0) {
    hi = lo - 1;
  }
}

// Branch-free: whether the remainder wraps is data-dependent (a mispredicted branch here
// cost more than the arithmetic).
inline void next_row(Edge& e) {
  const std::int64_t m = e.m + e.dm;
  const std::int64_t wrap = -static_cast<std::int64_t>(m >= e.den);  // 0 or all ones
  e.m = m - (e.den & wrap);
  e.q += e.dq - wrap;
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
    std::int64_t lo = bx0, hi = bx1;
    raster_detail::clip_span(e0, lo, hi);
    raster_detail::clip_span(e1, lo, hi);
    raster_detail::clip_span(e2, lo, hi);
    if (lo <= hi) span(y, static_cast<int>(lo), static_cast<int>(hi));
    raster_detail::next_row(e0);
    raster_detail::next_row(e1);
    raster_detail::next_row(e2);
  }
  return true;
}

}  // namespace engine
