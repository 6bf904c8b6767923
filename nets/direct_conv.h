// Direct convolution for the presets' layers: each output row computed from the image
// itself, without a chunk's im2col columns, and with the arithmetic Eigen's product gives
// it on those columns, so the bits are the im2col path's.
//
//   if (nets::direct_conv_applies(c)) {
//     nets::transpose_conv_weights(c, w, wt);                     // wt [taps, cout]
//     if (nets::direct_conv_call_fits(c, r1 - r0))                // rows of one product call
//       nets::direct_conv_rows(c, images, wt, bias, r0, r1, y);   // rows as im2col_rows
//   }
//
// Why the bits are the same (Eigen 3.4's gebp on Y^T = W X^T, W being its left operand, the
// call's rows its right-hand columns, 4 at a time from the call's start, the rest one by
// one): each output element has one accumulator, started at +0, which gets each tap's w * x
// by one fused multiply-add; then y = bias + accumulator (y was preset to the bias). With
// 16 channels every channel goes through the two-packet kernel, which adds the taps in
// column order. With 32 channels, 0-23 go through the three-packet kernel (column order
// too) and 24-31 through the one-packet kernel, which for a group of 4 rows sums the even
// and the odd taps of the first taps & ~7 in two accumulators, adds them, then the rest in
// order; for the call's last rows % 4 (one by one) it adds all taps in order. All of that
// holds while the depth is one kc block and Eigen's blocks over the channels and the rows
// keep each channel in its kernel and each row in its group, which direct_conv_call_fits
// checks with Eigen's own blocking. This file does exactly that per
// element; a padding tap is a +0 value, as in the columns. tests/nets/direct_conv_test.cc
// compares it bit for bit with the im2col path.
#pragma once

#include <cstdint>

#include "nets/layers.h"

namespace nets {

// 16 channels: the presets' first layers (8x8 on the ego image: 64 taps; 4x4 on a patch:
// 16), read in place from the image, so no padding.
inline constexpr int kMaxDirectTaps16 = 64;
// 32 channels: the presets' second layers (4x4 over 16 channels: 256 taps), padded or not;
// one kc block holds 288 taps at the pinned cache sizes. A padded layer's windows are read
// from a copy of the image with its zero border, on the stack.
inline constexpr int kMaxDirectTaps32 = 512;

bool direct_conv_applies(const Conv2d& c);
// Whether one product call of `rows` rows has the single kc and mc block the kernels assume
// (and is a matrix product at all: Eigen takes one row as a matrix-vector product).
bool direct_conv_call_fits(const Conv2d& c, std::int64_t rows);
// Tests compare the two paths: off makes forward() and backward() build im2col columns for
// every layer.
void set_direct_conv_enabled(bool on);
bool direct_conv_enabled();

// wt[t * cout + o] = w[o * taps + t].
void transpose_conv_weights(const Conv2d& c, const float* w, float* wt);
// y rows [r0, r1) of a chunk of NHWC images x (row r = image r / positions, position r %
// positions; y row r at y + r * cout) = bias + the convolution; no activation. [r0, r1) is
// one product call's rows.
void direct_conv_rows(const Conv2d& c, const float* x, const float* wt, const float* bias,
                      std::int64_t r0, std::int64_t r1, float* y);

// The weight gradient without the chunk's columns: gw += dY^T X over one chunk of images
// (rows = images * positions), for channels [o0, o1) (one task of gemm_dytx's split), with
// the arithmetic Eigen's product on the columns gives it (nets/direct_conv_backward.cc):
//
//   if (nets::direct_weight_grad_applies(c) && nets::direct_weight_grad_call_fits(c, rows, o1 -
//   o0))
//     nets::direct_weight_grad(c, images, dy, rows, o0, o1, gw);   // padded layers: the
//                                                                  // images' padded copies
//
// Eigen computes dW^T = X^T dY: the taps are its left-hand rows, 24 at a time through its
// three-packet kernel and a last 16 through its two-packet one (both add in order), the
// channels its right-hand columns, 4 at a time; the rows are the depth, in kc blocks. Each
// element gets, per kc block in order, an accumulator started at +0 that adds x * dy by one
// fused multiply-add per row, then gw + accumulator. That holds for taps % 24 of 0 or 16,
// whole groups of 4 channels, taps read 8 at a time in place (k * cin a multiple of 8), and
// Eigen's blocks over the taps and the channels leaving each element in its kernel.
bool direct_weight_grad_applies(const Conv2d& c);
bool direct_weight_grad_call_fits(const Conv2d& c, std::int64_t rows, std::int64_t channels);
void direct_weight_grad(const Conv2d& c, const float* x, const float* dy, std::int64_t rows,
                        std::int64_t o0, std::int64_t o1, float* gw);

// The input gradient without the columns' gradient: dx of images [i0, i1) of a chunk =
// col2im(dY W), each position's column values with Eigen's arithmetic for dY W (the taps
// its left-hand rows through its three- and two-packet kernels, the channels the depth, one
// kc block: each value an accumulator from +0 adding w * dy per channel in order), added
// into dx position by position as col2im_image does. Any split into images gives the same
// bits; direct_input_grad_call_fits checks each of gemm_dyw's calls of `rows` rows.
bool direct_input_grad_applies(const Conv2d& c);
bool direct_input_grad_call_fits(const Conv2d& c, std::int64_t rows);
void direct_input_grad(const Conv2d& c, const float* dy, const float* w, std::int64_t i0,
                       std::int64_t i1, float* dx);

}  // namespace nets
