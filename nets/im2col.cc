#include "nets/im2col.h"

#include <cstring>

namespace nets {

namespace {

// n floats from s to d. The convolutions' rows are short (4 to 64 floats for the presets'
// first layers) and a libc call per row cost more than the copy: those widths get copies of
// a size the compiler knows, which it inlines.
inline void copy_floats(float* d, const float* s, int n) {
  switch (n) {
    case 4:
      std::memcpy(d, s, 4 * sizeof(float));
      return;
    case 8:
      std::memcpy(d, s, 8 * sizeof(float));
      return;
    default:
      break;
  }
  if (n % 8 == 0 && n <= 64) {
    for (int i = 0; i < n; i += 8) std::memcpy(d + i, s + i, 8 * sizeof(float));
    return;
  }
  std::memcpy(d, s, sizeof(float) * n);
}

}  // namespace

ConvPosition conv_position(const Conv2d& c, std::int64_t row) {
  const std::int64_t pos = static_cast<std::int64_t>(c.hout) * c.wout;
  ConvPosition at;
  at.image = row / pos;
  at.oy = static_cast<int>((row % pos) / c.wout);
  at.ox = static_cast<int>((row % pos) % c.wout);
  return at;
}

const float* window_start(const Conv2d& c, const float* x, const ConvPosition& at) {
  return x + at.image * in_size(c) +
         (static_cast<std::int64_t>(at.oy) * c.stride * c.win + at.ox * c.stride) * c.cin;
}

void tap_offsets(const Conv2d& c, int* offset) {
  for (int ky = 0, t = 0; ky < c.k; ++ky)
    for (int kx = 0; kx < c.k; ++kx)
      for (int ch = 0; ch < c.cin; ++ch) offset[t++] = (ky * c.win + kx) * c.cin + ch;
}

Conv2d unpadded(const Conv2d& c) {
  Conv2d u = c;
  u.hin = c.hin + 2 * c.pad;
  u.win = c.win + 2 * c.pad;
  u.pad = 0;
  return u;
}

void pad_image(const Conv2d& c, const float* img, float* out) {
  const int wp = c.win + 2 * c.pad, row = wp * c.cin;
  for (int y = 0; y < c.hin + 2 * c.pad; ++y) {
    float* d = out + static_cast<std::int64_t>(y) * row;
    const int iy = y - c.pad;
    if (iy < 0 || iy >= c.hin) {
      std::memset(d, 0, sizeof(float) * row);
      continue;
    }
    std::memset(d, 0, sizeof(float) * c.pad * c.cin);
    std::memcpy(d + c.pad * c.cin, img + static_cast<std::int64_t>(iy) * c.win * c.cin,
                sizeof(float) * c.win * c.cin);
    std::memset(d + (c.pad + c.win) * c.cin, 0, sizeof(float) * c.pad * c.cin);
  }
}

void im2col_row(const Conv2d& c, const float* img, int oy, int ox, float* out) {
  const int kc = c.k * c.cin;
  const int iy0 = oy * c.stride - c.pad, ix0 = ox * c.stride - c.pad;
  const bool inside_x = ix0 >= 0 && ix0 + c.k <= c.win;
  for (int ky = 0; ky < c.k; ++ky) {
    float* dst = out + ky * kc;
    const int iy = iy0 + ky;
    if (iy < 0 || iy >= c.hin) {
      std::memset(dst, 0, sizeof(float) * kc);
      continue;
    }
    if (inside_x) {
      copy_floats(dst, img + (static_cast<std::int64_t>(iy) * c.win + ix0) * c.cin, kc);
      continue;
    }
    for (int kx = 0; kx < c.k; ++kx) {
      const int ix = ix0 + kx;
      if (ix < 0 || ix >= c.win)
        std::memset(dst + kx * c.cin, 0, sizeof(float) * c.cin);
      else
        copy_floats(dst + kx * c.cin, img + (static_cast<std::int64_t>(iy) * c.win + ix) * c.cin,
                    c.cin);
    }
  }
}

void im2col_rows(const Conv2d& c, const float* x, std::int64_t r0, std::int64_t r1, float* cols) {
  const std::int64_t row_len = static_cast<std::int64_t>(c.k) * c.k * c.cin;
  const std::int64_t img_floats = in_size(c);
  ConvPosition at = conv_position(c, r0);
  for (std::int64_t r = r0; r < r1; ++r, next_position(c, at))
    im2col_row(c, x + at.image * img_floats, at.oy, at.ox, cols + r * row_len);
}

void col2im_row(const Conv2d& c, const float* row, int oy, int ox, float* img) {
  const int kc = c.k * c.cin;
  const int iy0 = oy * c.stride - c.pad, ix0 = ox * c.stride - c.pad;
  for (int ky = 0; ky < c.k; ++ky) {
    const int iy = iy0 + ky;
    if (iy < 0 || iy >= c.hin) continue;
    const float* s = row + ky * kc;
    for (int kx = 0; kx < c.k; ++kx) {
      const int ix = ix0 + kx;
      if (ix < 0 || ix >= c.win) continue;
      float* d = img + (static_cast<std::int64_t>(iy) * c.win + ix) * c.cin;
      const float* sk = s + kx * c.cin;
      for (int ch = 0; ch < c.cin; ++ch) d[ch] += sk[ch];
    }
  }
}

void col2im_image(const Conv2d& c, const float* cols, float* img) {
  const std::int64_t row_len = static_cast<std::int64_t>(c.k) * c.k * c.cin;
  std::memset(img, 0, sizeof(float) * in_size(c));
  for (int oy = 0; oy < c.hout; ++oy)
    for (int ox = 0; ox < c.wout; ++ox, cols += row_len) col2im_row(c, cols, oy, ox, img);
}

}  // namespace nets
