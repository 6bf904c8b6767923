// Nearest 2x upsampling followed by a 3x3 convolution (stride 1, pad 1) to one channel,
// computed straight from the low-resolution image: the COBRA decoder's last layer.
//
//   nets::Conv2d c = nets::make_conv(params, cin, 1, 3, 1, 1, 2 * h, 2 * w, "dec.out");
//   nets::forward_upsampled(params, c, low, n, y, pool);          // low [n, h, w, cin]
//   nets::backward_upsampled(params, c, low, dy, n, dlow, pool);  // y, dy [n, 2h, 2w]
//
// Why not upsample2x + the im2col convolution: with one output channel the product is a
// matrix-vector one, so the layer is bound by memory, and its columns hold 9 x 4 = 36 floats
// per low-resolution input float (for a 32 x 32 patch from 32 channels, 1.2 MB per patch,
// written and read in the forward pass and three times more in the backward). Here each
// output pixel reads a 2x2 block of the low-resolution image in place, with weights summed
// from the 3x3 ones for its phase (docs/nets.md "Layers and losses"): 4 taps instead of 9.
//
// The function is the same as upsample2x + forward(Conv2d) (same parameters, same layout);
// the float sums run in another order, so results agree to rounding, not bit for bit
// (tests/nets/upsampled_conv_test.cc). For any thread count the bits are the same: images
// are split between threads for y and dlow, the weight gradient by phase tap, each element
// summed in one fixed order.
#pragma once

#include "nets/layers.h"
#include "nets/params.h"
#include "nets/thread_pool.h"

namespace nets {

// Input channels a layer may have (a per-pixel accumulator of this size lives on the stack).
inline constexpr int kMaxUpsampledCin = 256;

// Throws std::invalid_argument unless c is a 3x3, stride-1, pad-1 conv to one channel on
// even sides with at most kMaxUpsampledCin inputs.
void check_upsampled(const Conv2d& c);

// y [n, c.hout, c.wout] = conv(upsample2x(low)), low [n, c.hin / 2, c.win / 2, c.cin].
void forward_upsampled(const Params& p, const Conv2d& c, const float* low, int n, float* y,
                       ThreadPool* pool = nullptr);
// Adds the weight and bias gradients; writes dlow [n, c.hin / 2, c.win / 2, c.cin], the
// gradient with respect to the low-resolution input (the upsampling's backward included).
void backward_upsampled(Params& p, const Conv2d& c, const float* low, const float* dy, int n,
                        float* dlow, ThreadPool* pool = nullptr);

}  // namespace nets
