// Direct convolution for the presets' first layers (16 output channels, no padding, at most
// kMaxDirectTaps taps): each output row computed from the image itself, without building
// its im2col columns, and with the arithmetic Eigen's product gives it on those columns, so
// the bits are the im2col path's.
//
//   if (nets::direct_conv_applies(c)) {
//     nets::transpose_conv_weights(c, w, wt);                       // wt [taps, 16]
//     nets::direct_conv_rows(c, images, wt, bias, r0, r1, y);       // rows as im2col_rows
//   }
//
// Why the bits are the same (Eigen 3.4's gebp on Y^T = W X^T, W being its left operand):
// with 16 output channels every channel goes through its two-packet micro kernel, which
// keeps one accumulator per output element, starts it at +0 and adds each tap's w * x with
// one fused multiply-add, in column order; then y = bias + accumulator (y was preset to the
// bias). The depth is one kc block and one mc block holds the 16 channels at these sizes.
// This file does exactly that per element (padding taps would be +0 values; there are none
// here). tests/nets/direct_conv_test.cc compares it bit for bit with the im2col path.
#pragma once

#include <cstdint>

#include "nets/layers.h"

namespace nets {

// Taps (k * k * cin) up to which the direct path is used: the presets' first layers have
// 64 (8x8 on the ego image) and 16 (4x4 on a patch), far inside one of Eigen's kc blocks.
inline constexpr int kMaxDirectTaps = 64;
inline constexpr int kDirectConvChannels = 16;

bool direct_conv_applies(const Conv2d& c);
// Tests compare the two paths: off makes forward() build im2col columns for every layer.
void set_direct_conv_enabled(bool on);

// wt[t * 16 + o] = w[o * taps + t].
void transpose_conv_weights(const Conv2d& c, const float* w, float* wt);
// y rows [r0, r1) of a chunk of NHWC images x (row r = image r / positions, position r %
// positions; y row r at y + r * 16) = bias + the convolution; no activation.
void direct_conv_rows(const Conv2d& c, const float* x, const float* wt, const float* bias,
                      std::int64_t r0, std::int64_t r1, float* y);

}  // namespace nets
