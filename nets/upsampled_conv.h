// Nearest 2x upsampling followed by a 3x3 convolution (stride 1, pad 1), computed straight
// from the low-resolution image: the COBRA decoder's three convolutions.
//
//   nets::Conv2d c = nets::make_conv(params, cin, cout, 3, 1, 1, 2 * h, 2 * w, "dec.conv");
//   nets::forward_upsampled(params, c, low, n, y, scratch, Act::kLeaky, pool);
//   nets::backward_upsampled(params, c, low, dy, n, dlow, scratch, pool);
//   // low, dlow [n, h, w, cin];  y, dy [n, 2h, 2w, cout]
//
// Why not upsample2x + the im2col convolution: output pixel (2i + a, 2j + b) reads only a
// 2x2 block of the low-resolution image, with weights that are sums of the 3x3 ones for its
// phase (a, b) (docs/nets.md "Layers and losses"). So each phase is a 2x2 convolution of the
// low-resolution image: 4 taps instead of 9, and columns of 4 x cin floats per output pixel
// built from the small image instead of 9 x cin from the upsampled copy. With one output
// channel a product would be a matrix-vector one, bound by memory; that case is a dot
// product per output pixel, without columns.
//
// The function is the same as upsample2x + forward(Conv2d) (same parameters, same layout);
// the float sums run in another order, so results agree to rounding, not bit for bit
// (tests/nets/upsampled_conv_test.cc). For any thread count the bits are the same: products
// are split as nets/gemm.h splits them, images between threads for the input gradient,
// and the phase weights' gradient is folded back into the 3x3 weights in one fixed order.
#pragma once

#include <cstddef>

#include "arena/arena.h"
#include "nets/layers.h"
#include "nets/params.h"
#include "nets/thread_pool.h"

namespace nets {

// Input channels a layer may have (the one-channel case keeps per-pixel state on the stack).
inline constexpr int kMaxUpsampledCin = 256;

// Throws std::invalid_argument unless c is a 3x3, stride-1, pad-1 conv on even sides with
// 1..kMaxUpsampledCin inputs (hin, win are the upsampled sides).
void check_upsampled(const Conv2d& c);

// Scratch floats one forward or backward call on n images takes.
std::size_t upsampled_scratch_floats(const Conv2d& c, int n);

// y [n, c.hout, c.wout, c.cout] = act(conv(upsample2x(low))), low [n, c.hin/2, c.win/2, c.cin].
void forward_upsampled(const Params& p, const Conv2d& c, const float* low, int n, float* y,
                       arena::Arena& scratch, Act act = Act::kNone, ThreadPool* pool = nullptr);
// dy is the gradient with respect to the convolution's output (before any activation).
// Adds the weight and bias gradients; writes dlow [n, c.hin/2, c.win/2, c.cin], the gradient
// with respect to the low-resolution input (the upsampling's backward included).
void backward_upsampled(Params& p, const Conv2d& c, const float* low, const float* dy, int n,
                        float* dlow, arena::Arena& scratch, ThreadPool* pool = nullptr);

}  // namespace nets
