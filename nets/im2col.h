// A convolution's input windows as the rows of a matrix (im2col), the layout its products
// take, the way back (col2im), and the walk over a chunk's output positions that every
// row-wise pass over a convolution shares.
//
//   nets::im2col_rows(c, images, r0, r1, cols);      // rows [r0, r1) of a chunk's columns
//   nets::col2im_image(c, image_cols, image_grad);   // one image's column gradient summed
//   for (nets::ConvPosition at = nets::conv_position(c, r0); ...; nets::next_position(c, at))
//
// Row r of a chunk of NHWC images is image r / positions at position r % positions (oy, ox);
// its k * k * cin values run in (ky, kx, channel) order, +0 where the window leaves the
// image (padding).
#pragma once

#include <cstdint>

#include "nets/layers.h"

namespace nets {

struct ConvPosition {
  std::int64_t image = 0;
  int oy = 0, ox = 0;
};

ConvPosition conv_position(const Conv2d& c, std::int64_t row);
// the position of the next row (row-major over positions, then the next image)
inline void next_position(const Conv2d& c, ConvPosition& at) {
  if (++at.ox < c.wout) return;
  at.ox = 0;
  if (++at.oy < c.hout) return;
  at.oy = 0;
  ++at.image;
}

// Reading windows in place (no padding: every window is inside its image):
// the first value of position `at`'s window in the chunk x,
const float* window_start(const Conv2d& c, const float* x, const ConvPosition& at);
// and each tap's offset from it, in column order (offset[t] for t < k*k*cin).
void tap_offsets(const Conv2d& c, int* offset);
// A padded layer read in place from copies of its images with their zero border: the
// geometry of those copies (the same layer without padding) and the copy of one image
// (in_size(unpadded(c)) floats).
Conv2d unpadded(const Conv2d& c);
void pad_image(const Conv2d& c, const float* img, float* out);

// One row: the window of output position (oy, ox) of one NHWC image -> k*k*cin values.
void im2col_row(const Conv2d& c, const float* img, int oy, int ox, float* out);
// Rows [r0, r1) of a chunk of images x into cols (row r at cols + r * k*k*cin).
void im2col_rows(const Conv2d& c, const float* x, std::int64_t r0, std::int64_t r1, float* cols);
// One image's gradient from its columns' gradients (written, not accumulated), position
// by position in row order, each position's taps in column order: col2im_row adds one.
void col2im_image(const Conv2d& c, const float* cols, float* img);
void col2im_row(const Conv2d& c, const float* row, int oy, int ox, float* img);

}  // namespace nets
