// Layers with forward and backward over plain float arrays (views into arena memory).
//
//   nets::Linear fc = nets::make_linear(params, 512, 64, "attn.wq");   // reserve params
//   nets::finalize(params);  nets::init(params, fc, rng);
//   nets::forward(params, fc, x, rows, y);                 // y[rows,64] = x W^T + b
//   nets::backward(params, fc, x, dy, rows, dx, false);    // grads += ; dx = (or +=)
//
// Conventions (why: one layout everywhere, no transposes between layers):
// - Row-major. A batch of vectors is [rows, features]. Images are NHWC: [n, h, w, c], so a
//   conv output is directly a [n*h*w, c] matrix and a flattened image is h-major, then w,
//   then channel. Linear weights are [out, in] (PyTorch's layout); conv weights are
//   [out, ky, kx, in] (PyTorch's [out, in, ky, kx] permuted; the cross-check script does it).
// - backward() adds into parameter gradients and either overwrites dx (accumulate = false)
//   or adds to it (accumulate = true, for tensors used by several consumers). dx may be
//   nullptr when the input needs no gradient (e.g. pixels).
// - Scratch (im2col columns, attention probabilities) comes from the caller's arena inside
//   an arena::Mark; nothing here allocates from the heap.
#pragma once

#include <cstdint>

#include "arena/arena.h"
#include "engine/rng.h"
#include "nets/gemm.h"
#include "nets/params.h"
#include "nets/thread_pool.h"

namespace nets {

// LeakyReLU slope: PyTorch's nn.LeakyReLU default (the paper's table says only "Leaky ReLU").
inline constexpr float kLeakySlope = 0.01f;

// im2col columns are built in chunks of whole images so that the column buffer stays
// under this many floats (4 MiB: it fits the pinned L3 share together with the weights).
// A single image larger than this is still processed alone (its columns may exceed it).
inline constexpr std::size_t kConvColumnFloats = 1u << 20;

// Activation fused into a layer's forward pass (applied to each block of output rows right
// after its product, while it is in cache; the same bits as a separate leaky_relu pass).
enum class Act { kNone, kLeaky };

// Every forward/backward below takes an optional ThreadPool: the work is split so that the
// results are bit-identical for any thread count (nets/gemm.h, docs/nets.md "Threads").

struct Linear {
  int in = 0, out = 0;
  ParamRef w, b;  // w [out, in], b [out]
};
Linear make_linear(Params& p, int in, int out, const char* name);
void init(Params& p, const Linear& l, engine::Rng& rng);
void forward(const Params& p, const Linear& l, const float* x, int rows, float* y,
             Act act = Act::kNone, ThreadPool* pool = nullptr);
void backward(Params& p, const Linear& l, const float* x, const float* dy, int rows, float* dx,
              bool accumulate, ThreadPool* pool = nullptr);
// The forward pass on gathered rows (nets::gather_rows of this layer's input by the
// nets::needed_row_ranges of its rows, cut with min_rows): x and y hold gathered_rows(ranges) rows,
// and each gets the bits the whole forward pass gives its row.
void forward_gathered(const Params& p, const Linear& l, const float* x, float* y,
                      const RowRange* ranges, int nranges, std::int64_t min_rows, Act act,
                      ThreadPool* pool = nullptr);

struct Conv2d {
  int cin = 0, cout = 0, k = 0, stride = 1, pad = 0;
  int hin = 0, win = 0, hout = 0, wout = 0;
  ParamRef w, b;  // w [cout, k, k, cin], b [cout]
};
Conv2d make_conv(Params& p, int cin, int cout, int k, int stride, int pad, int hin, int win,
                 const char* name);
void init(Params& p, const Conv2d& c, engine::Rng& rng);
std::int64_t in_size(const Conv2d& c);   // floats per image in
std::int64_t out_size(const Conv2d& c);  // floats per image out
void forward(const Params& p, const Conv2d& c, const float* x, int n, float* y,
             arena::Arena& scratch, Act act = Act::kNone, ThreadPool* pool = nullptr);
void backward(Params& p, const Conv2d& c, const float* x, const float* dy, int n, float* dx,
              arena::Arena& scratch, ThreadPool* pool = nullptr);

// In place. Backward uses the output's sign, which equals the input's for a positive slope.
void leaky_relu(float* x, std::int64_t n);
void leaky_relu_backward(const float* y, float* dy, std::int64_t n);

// Nearest-neighbour 2x upsampling of NHWC images (the COBRA decoder's upsampling).
void upsample2x(const float* x, int n, int h, int w, int c, float* y);
void upsample2x_backward(const float* dy, int n, int h, int w, int c, float* dx);

// Scaled dot-product attention, per batch element b:
//   S = Q_b K_b^T / sqrt(dk) over keys with mask[b, j] != 0;  P = softmax_j(S);  out_b = P V_b
// Q [B, nq, dk], K [B, nk, dk], V [B, nk, dv], mask [B, nk] (1 present, 0 absent),
// out [B, nq, dv], probs [B, nq, nk] (kept for backward; absent keys get probability 0).
// A batch element with no present key gives out = 0 (nothing to attend to).
// Eq. 1 of the paper is Q = Z W^q, K = Z W^k, V = Z; eq. 3 is nq = 1 with Q = W^q z_ctx.
// exp is engine::detmath (double), the row sums are in double.
void attention_forward(const float* q, const float* k, const float* v, const float* mask, int B,
                       int nq, int nk, int dk, int dv, float* probs, float* out,
                       ThreadPool* pool = nullptr);
// Gradients are written (not accumulated) to dq, dk, dv; any of them may be nullptr.
void attention_backward(const float* q, const float* k, const float* v, const float* probs,
                        const float* dout, int B, int nq, int nk, int dk, int dv, float* dq,
                        float* dkey, float* dv_, arena::Arena& scratch, ThreadPool* pool = nullptr);

// Mean of the present rows: x [B, n, d], mask [B, n] -> y [B, d] (zero if none present).
void masked_mean(const float* x, const float* mask, int B, int n, int d, float* y);
void masked_mean_backward(const float* dy, const float* mask, int B, int n, int d, float* dx,
                          bool accumulate);

// y = a * b element-wise (eq. 7's multiplicative action encoding); backward da, db (+=).
void hadamard(const float* a, const float* b, std::int64_t n, float* y);
void hadamard_backward(const float* a, const float* b, const float* dy, std::int64_t n, float* da,
                       float* db);

// Row-wise concatenation / slicing of [rows, d] blocks: y[r] = [a[r], b[r], ...].
void concat_rows(const float* const* parts, const int* widths, int nparts, int rows, float* y);
// Split dy back: parts_grad[i][r] (+)= dy[r, slice i]; a nullptr entry is skipped.
void split_rows_grad(const float* dy, float* const* parts_grad, const int* widths, int nparts,
                     int rows, bool accumulate);

}  // namespace nets
