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

void col2im_image(const Conv2d& c, const float* cols, float* img) {
  const int kc = c.k * c.cin;
  const std::int64_t row_len = static_cast<std::int64_t>(c.k) * kc;
  std::memset(img, 0, sizeof(float) * in_size(c));
  const float* src = cols;
  for (int oy = 0; oy < c.hout; ++oy) {
    for (int ox = 0; ox < c.wout; ++ox) {
      const int iy0 = oy * c.stride - c.pad, ix0 = ox * c.stride - c.pad;
      for (int ky = 0; ky < c.k; ++ky) {
        const int iy = iy0 + ky;
        if (iy < 0 || iy >= c.hin) continue;
        const float* s = src + ky * kc;
        for (int kx = 0; kx < c.k; ++kx) {
          const int ix = ix0 + kx;
          if (ix < 0 || ix >= c.win) continue;
          float* d = img + (static_cast<std::int64_t>(iy) * c.win + ix) * c.cin;
          const float* sk = s + kx * c.cin;
          for (int ch = 0; ch < c.cin; ++ch) d[ch] += sk[ch];
        }
      }
      src += row_len;
    }
  }
}

}  // namespace nets
