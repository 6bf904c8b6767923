#include "nets/layers.h"

// Every large product goes through nets/gemm.h (chunked: no heap; split over the pool
// without changing bits). The small per-state products of attention stay here.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstring>
#if defined(__AVX__)
#include <immintrin.h>
#endif

#include "engine/detmath.h"
#include "nets/direct_conv.h"
#include "nets/gemm.h"
#include "nets/im2col.h"

namespace nets {

namespace {

using MatR = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using CMap = Eigen::Map<const MatR, Eigen::Unaligned>;
using MMap = Eigen::Map<MatR, Eigen::Unaligned>;
using CVec = Eigen::Map<const Eigen::VectorXf, Eigen::Unaligned>;
using MVec = Eigen::Map<Eigen::VectorXf, Eigen::Unaligned>;

// Y rows [r0, r1) = bias, then the activation after the product is added (one pass).
void set_bias_rows(float* y, const float* b, std::int64_t n, std::int64_t r0, std::int64_t r1) {
  MMap Y(y + r0 * n, r1 - r0, n);
  Y.rowwise() = CVec(b, n).transpose();
}
void activate_rows(Act act, float* y, std::int64_t n, std::int64_t r0, std::int64_t r1) {
  if (act == Act::kLeaky) leaky_relu(y + r0 * n, (r1 - r0) * n);
}

int images_per_chunk(const Conv2d& c) {
  const std::int64_t per = static_cast<std::int64_t>(c.hout) * c.wout * c.k * c.k * c.cin;
  std::int64_t n = static_cast<std::int64_t>(kConvColumnFloats) / std::max<std::int64_t>(per, 1);
  return static_cast<int>(std::max<std::int64_t>(n, 1));
}

}  // namespace

// ---- Linear ----

Linear make_linear(Params& p, int in, int out, const char* name) {
  Linear l;
  l.in = in;
  l.out = out;
  l.w = reserve(p, static_cast<std::size_t>(in) * out, name);
  l.b = reserve(p, out, name);
  return l;
}

void init(Params& p, const Linear& l, engine::Rng& rng) {
  const float bound = 1.0f / std::sqrt(static_cast<float>(l.in));
  init_uniform(p, l.w, bound, rng);
  init_uniform(p, l.b, bound, rng);
}

void forward(const Params& p, const Linear& l, const float* x, int rows, float* y, Act act,
             ThreadPool* pool) {
  const float* w = value(p, l.w);
  const float* b = value(p, l.b);
  const RowSplit s = split_rows(rows, static_cast<double>(l.in) * l.out, pool_threads(pool));
  parallel_for(pool, s.tasks(), [&](int t, int) {
    std::int64_t r0, r1;
    s.range(t, &r0, &r1);
    set_bias_rows(y, b, l.out, r0, r1);
    gemm_xwt_rows(x, w, y, l.in, l.out, r0, r1, true);
    activate_rows(act, y, l.out, r0, r1);
  });
}

void forward_gathered(const Params& p, const Linear& l, const float* x, float* y,
                      const RowRange* ranges, int nranges, std::int64_t min_rows, Act act,
                      ThreadPool* pool) {
  const float* w = value(p, l.w);
  const float* b = value(p, l.b);
  const int threads = pool_threads(pool);
  const double macs = static_cast<double>(l.in) * l.out;
  // each call split like a product of its rows (nets/gemm.h: the same bits at any count)
  int tasks = 0;
  for_each_gathered_call(ranges, nranges, min_rows, [&](std::int64_t, std::int64_t len) {
    tasks += split_rows(len, macs, threads).tasks();
  });
  parallel_for(pool, tasks, [&](int t, int) {
    int first = 0;
    for_each_gathered_call(ranges, nranges, min_rows, [&](std::int64_t start, std::int64_t len) {
      const RowSplit s = split_rows(len, macs, threads);
      if (t >= first && t < first + s.tasks()) {
        std::int64_t r0, r1;
        s.range(t - first, &r0, &r1);
        set_bias_rows(y, b, l.out, start + r0, start + r1);
        gemm_xwt_rows(x, w, y, l.in, l.out, start + r0, start + r1, true);
        activate_rows(act, y, l.out, start + r0, start + r1);
      }
      first += s.tasks();
    });
  });
}

void backward(Params& p, const Linear& l, const float* x, const float* dy, int rows, float* dx,
              bool accumulate, ThreadPool* pool) {
  // one region: the weight gradient split by its rows, the bias gradient (a reduction over
  // the batch) as one task, the input gradient split by its rows
  const int threads = pool_threads(pool);
  const RowSplit sw = split_rows(l.out, static_cast<double>(rows) * l.in, threads, kMinGradRows);
  const RowSplit sx =
      split_rows(dx != nullptr ? rows : 0, static_cast<double>(l.out) * l.in, threads);
  float* gw = grad(p, l.w);
  float* gb = grad(p, l.b);
  const float* w = value(p, l.w);
  const int nw = sw.tasks();
  parallel_for(pool, nw + 1 + sx.tasks(), [&](int t, int) {
    std::int64_t r0, r1;
    if (t < nw) {
      sw.range(t, &r0, &r1);
      gemm_dytx_rows(dy, x, gw, rows, l.out, l.in, r0, r1);
    } else if (t == nw) {
      sum_rows(dy, rows, l.out, gb);
    } else {
      sx.range(t - nw - 1, &r0, &r1);
      gemm_dyw_rows(dy, w, dx, l.out, l.in, r0, r1, accumulate);
    }
  });
}

// ---- Conv2d ----

Conv2d make_conv(Params& p, int cin, int cout, int k, int stride, int pad, int hin, int win,
                 const char* name) {
  Conv2d c;
  c.cin = cin;
  c.cout = cout;
  c.k = k;
  c.stride = stride;
  c.pad = pad;
  c.hin = hin;
  c.win = win;
  c.hout = (hin + 2 * pad - k) / stride + 1;
  c.wout = (win + 2 * pad - k) / stride + 1;
  c.w = reserve(p, static_cast<std::size_t>(cout) * k * k * cin, name);
  c.b = reserve(p, cout, name);
  return c;
}

void init(Params& p, const Conv2d& c, engine::Rng& rng) {
  const float bound = 1.0f / std::sqrt(static_cast<float>(c.k * c.k * c.cin));
  init_uniform(p, c.w, bound, rng);
  init_uniform(p, c.b, bound, rng);
}

std::int64_t in_size(const Conv2d& c) {
  return static_cast<std::int64_t>(c.hin) * c.win * c.cin;
}
std::int64_t out_size(const Conv2d& c) {
  return static_cast<std::int64_t>(c.hout) * c.wout * c.cout;
}

void forward(const Params& p, const Conv2d& c, const float* x, int n, float* y,
             arena::Arena& scratch, Act act, ThreadPool* pool) {
  const int kk = c.k * c.k * c.cin;
  const int pos = c.hout * c.wout;
  const int chunk = images_per_chunk(c);
  const float* w = value(p, c.w);
  const float* b = value(p, c.b);
  arena::Mark mark(scratch);
  // the presets' layers read their images directly (nets/direct_conv.h: the same bits);
  // a call that does not fit that path builds its columns
  const bool direct = direct_conv_applies(c);
  float* wt = nullptr;
  if (direct) {
    wt = LK_ALLOC(scratch, float, static_cast<std::size_t>(kk) * c.cout);
    transpose_conv_weights(c, w, wt);
  }
  // each task builds the columns of its own rows and multiplies them while they are hot
  const auto split_of = [&](int i0) {
    return split_rows(static_cast<std::int64_t>(std::min(chunk, n - i0)) * pos,
                      static_cast<double>(kk) * c.cout, pool_threads(pool));
  };
  bool all_direct = direct;
  for (int i0 = 0; i0 < n && all_direct; i0 += chunk) {
    const RowSplit s = split_of(i0);
    for (int t = 0; t < s.tasks(); ++t) {
      std::int64_t r0, r1;
      s.range(t, &r0, &r1);
      all_direct = all_direct && direct_conv_call_fits(c, r1 - r0);
    }
  }
  float* cols = all_direct ? nullptr
                           : LK_ALLOC(scratch, float,
                                      static_cast<std::size_t>(std::min(chunk, n)) * pos * kk);
  for (int i0 = 0; i0 < n; i0 += chunk) {
    const float* xc = x + i0 * in_size(c);
    float* yc = y + i0 * out_size(c);
    const RowSplit s = split_of(i0);
    parallel_for(pool, s.tasks(), [&](int t, int) {
      std::int64_t r0, r1;
      s.range(t, &r0, &r1);
      if (direct && direct_conv_call_fits(c, r1 - r0)) {
        direct_conv_rows(c, xc, wt, b, r0, r1, yc);
      } else {
        im2col_rows(c, xc, r0, r1, cols);
        set_bias_rows(yc, b, c.cout, r0, r1);
        gemm_xwt_rows(cols, w, yc, kk, c.cout, r0, r1, true);
      }
      activate_rows(act, yc, c.cout, r0, r1);
    });
  }
}

void backward(Params& p, const Conv2d& c, const float* x, const float* dy, int n, float* dx,
              arena::Arena& scratch, ThreadPool* pool) {
  const int kk = c.k * c.k * c.cin;
  const int pos = c.hout * c.wout;
  const int chunk = images_per_chunk(c);
  const int threads = pool_threads(pool);
  float* gw = grad(p, c.w);
  float* gb = grad(p, c.b);
  const float* w = value(p, c.w);
  arena::Mark mark(scratch);
  const std::size_t cap = static_cast<std::size_t>(std::min(chunk, n)) * pos * kk;
  // the weight gradient reads the images (or their padded copies) when it can (the same
  // bits, nets/direct_conv.h), else the chunk's columns
  const std::size_t padded = static_cast<std::size_t>(in_size(unpadded(c)));
  const bool direct = direct_weight_grad_applies(c) && padded <= cap / std::min(chunk, n);
  // the input gradient too, from dY and W without the columns' gradient, when every
  // product call of the columns path fits
  const auto input_split = [&](std::int64_t rows) {
    return split_rows(dx != nullptr ? rows : 0, static_cast<double>(c.cout) * kk, threads);
  };
  const auto direct_input = [&](std::int64_t rows) {
    if (dx == nullptr || !direct_input_grad_applies(c)) return false;
    const RowSplit sx = input_split(rows);
    for (int t = 0; t < sx.tasks(); ++t) {
      std::int64_t r0, r1;
      sx.range(t, &r0, &r1);
      if (!direct_input_grad_call_fits(c, r1 - r0)) return false;
    }
    return true;
  };
  bool all_direct_input = true;
  for (int i0 = 0; i0 < n; i0 += chunk)
    all_direct_input =
        all_direct_input && direct_input(std::int64_t{std::min(chunk, n - i0)} * pos);
  float* cols = LK_ALLOC(scratch, float, cap);
  float* dcols = dx != nullptr && !all_direct_input ? LK_ALLOC(scratch, float, cap) : nullptr;
  for (int i0 = 0; i0 < n; i0 += chunk) {
    const int cn = std::min(chunk, n - i0);
    const std::int64_t rows = static_cast<std::int64_t>(cn) * pos;
    const float* dyc = dy + i0 * out_size(c);
    const float* xc = x + i0 * in_size(c);
    // weight gradient by its rows, bias gradient as one task, column gradient by its rows
    const RowSplit sw = split_rows(c.cout, static_cast<double>(rows) * kk, threads, kMinGradRows);
    bool direct_chunk = direct;
    for (int t = 0; t < sw.tasks() && direct_chunk; ++t) {
      std::int64_t r0, r1;
      sw.range(t, &r0, &r1);
      direct_chunk = direct_weight_grad_call_fits(c, rows, r1 - r0);
    }
    // the images' padded copies, or the columns of the whole chunk (the weight gradient
    // sums over all of them), in the same buffer
    const float* xw = direct_chunk && c.pad == 0 ? xc : cols;
    if (!direct_chunk || c.pad > 0) {
      const RowSplit sc =
          split_rows(direct_chunk ? cn : rows, static_cast<double>(kk) * c.cout, threads);
      parallel_for(pool, sc.tasks(), [&](int t, int) {
        std::int64_t r0, r1;
        sc.range(t, &r0, &r1);
        if (!direct_chunk) {
          im2col_rows(c, xc, r0, r1, cols);
          return;
        }
        for (std::int64_t i = r0; i < r1; ++i)
          pad_image(c, xc + i * in_size(c), cols + i * static_cast<std::int64_t>(padded));
      });
    }
    const bool direct_dx = direct_input(rows);
    const RowSplit sx = input_split(direct_dx ? 0 : rows);
    const int nw = sw.tasks();
    parallel_for(pool, nw + 1 + sx.tasks(), [&](int t, int) {
      std::int64_t r0, r1;
      if (t < nw) {
        sw.range(t, &r0, &r1);
        if (direct_chunk)
          direct_weight_grad(c, xw, dyc, rows, r0, r1, gw);
        else
          gemm_dytx_rows(dyc, xw, gw, rows, c.cout, kk, r0, r1);
      } else if (t == nw) {
        sum_rows(dyc, rows, c.cout, gb);
      } else {
        sx.range(t - nw - 1, &r0, &r1);
        gemm_dyw_rows(dyc, w, dcols, c.cout, kk, r0, r1, false);
      }
    });
    if (dx == nullptr) continue;
    // col2im image by image (an image's gradient depends on its own columns only)
    const int parts = std::min(threads, cn);
    float* dxc = dx + i0 * in_size(c);
    parallel_for(pool, parts, [&](int t, int) {
      const int first = t * cn / parts, end = (t + 1) * cn / parts;
      if (direct_dx) {
        direct_input_grad(c, dyc, w, first, end, dxc);
        return;
      }
      for (int i = first; i < end; ++i)
        col2im_image(c, dcols + static_cast<std::int64_t>(i) * pos * kk,
                     dxc + static_cast<std::int64_t>(i) * in_size(c));
    });
  }
}

// ---- element-wise ----

// std::max(v, 0.01 v) is v for v > 0 (and for +-0, +inf, NaN: the same bits as the branch)
// and 0.01 v otherwise; unlike the branch, the compiler vectorizes it.
void leaky_relu(float* x, std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i) {
    const float v = x[i];
    x[i] = std::max(v, v * kLeakySlope);
  }
}

// dy > 0 ? dy : 0.01 dy, eight at a time (the compiler keeps the branch of the scalar loop):
// an ordered compare is false for NaN as `>` is, and the products are the scalar ones.
void leaky_relu_backward(const float* y, float* dy, std::int64_t n) {
  std::int64_t i = 0;
#if defined(__AVX__)
  const __m256 zero = _mm256_setzero_ps(), slope = _mm256_set1_ps(kLeakySlope);
  for (; i + 8 <= n; i += 8) {
    const __m256 d = _mm256_loadu_ps(dy + i);
    const __m256 pos = _mm256_cmp_ps(_mm256_loadu_ps(y + i), zero, _CMP_GT_OQ);
    _mm256_storeu_ps(dy + i, _mm256_blendv_ps(_mm256_mul_ps(d, slope), d, pos));
  }
#endif
  for (; i < n; ++i) dy[i] = y[i] > 0.0f ? dy[i] : dy[i] * kLeakySlope;
}

void upsample2x(const float* x, int n, int h, int w, int c, float* y) {
  const int H = 2 * h, W = 2 * w;
  for (int i = 0; i < n; ++i)
    for (int yy = 0; yy < H; ++yy)
      for (int xx = 0; xx < W; ++xx)
        std::memcpy(y + ((static_cast<std::int64_t>(i) * H + yy) * W + xx) * c,
                    x + ((static_cast<std::int64_t>(i) * h + yy / 2) * w + xx / 2) * c,
                    sizeof(float) * c);
}

void upsample2x_backward(const float* dy, int n, int h, int w, int c, float* dx) {
  const int H = 2 * h, W = 2 * w;
  std::memset(dx, 0, sizeof(float) * n * h * w * c);
  for (int i = 0; i < n; ++i)
    for (int yy = 0; yy < H; ++yy)
      for (int xx = 0; xx < W; ++xx) {
        const float* s = dy + ((static_cast<std::int64_t>(i) * H + yy) * W + xx) * c;
        float* d = dx + ((static_cast<std::int64_t>(i) * h + yy / 2) * w + xx / 2) * c;
        for (int ch = 0; ch < c; ++ch) d[ch] += s[ch];
      }
}

// ---- attention ----

void attention_forward(const float* q, const float* k, const float* v, const float* mask, int B,
                       int nq, int nk, int dk, int dv, float* probs, float* out, ThreadPool* pool) {
  const float scale = 1.0f / std::sqrt(static_cast<float>(dk));
  // one task per batch element: each writes only its own probabilities and outputs
  parallel_for(pool, B, [&](int b, int) {
    CMap Q(q + static_cast<std::int64_t>(b) * nq * dk, nq, dk);
    CMap K(k + static_cast<std::int64_t>(b) * nk * dk, nk, dk);
    CMap V(v + static_cast<std::int64_t>(b) * nk * dv, nk, dv);
    MMap P(probs + static_cast<std::int64_t>(b) * nq * nk, nq, nk);
    MMap O(out + static_cast<std::int64_t>(b) * nq * dv, nq, dv);
    const float* mb = mask + static_cast<std::int64_t>(b) * nk;
    P.noalias() = Q * K.transpose();
    for (int i = 0; i < nq; ++i) {
      float mx = -INFINITY;
      for (int j = 0; j < nk; ++j)
        if (mb[j] != 0.0f) mx = std::max(mx, P(i, j) * scale);
      if (mx == -INFINITY) {  // no present key
        for (int j = 0; j < nk; ++j) P(i, j) = 0.0f;
        continue;
      }
      double sum = 0.0;
      for (int j = 0; j < nk; ++j) {
        if (mb[j] == 0.0f) {
          P(i, j) = 0.0f;
          continue;
        }
        const double e = engine::detmath::exp(static_cast<double>(P(i, j) * scale - mx));
        P(i, j) = static_cast<float>(e);
        sum += e;
      }
      const double inv = 1.0 / sum;
      for (int j = 0; j < nk; ++j) P(i, j) = static_cast<float>(P(i, j) * inv);
    }
    O.noalias() = P * V;
  });
}

void attention_backward(const float* q, const float* k, const float* v, const float* probs,
                        const float* dout, int B, int nq, int nk, int dk, int dv, float* dq,
                        float* dkey, float* dv_, arena::Arena& scratch, ThreadPool* pool) {
  const float scale = 1.0f / std::sqrt(static_cast<float>(dk));
  arena::Mark mark(scratch);
  // dS scratch per thread, each slot on its own 64-byte boundary like a single one
  const std::size_t slot = (static_cast<std::size_t>(nq) * nk + 15) & ~std::size_t{15};
  float* ds_all = LK_ALLOC(scratch, float, slot* pool_threads(pool));
  parallel_for(pool, B, [&](int b, int thread) {
    float* ds = ds_all + slot * thread;
    CMap Q(q + static_cast<std::int64_t>(b) * nq * dk, nq, dk);
    CMap K(k + static_cast<std::int64_t>(b) * nk * dk, nk, dk);
    CMap V(v + static_cast<std::int64_t>(b) * nk * dv, nk, dv);
    CMap P(probs + static_cast<std::int64_t>(b) * nq * nk, nq, nk);
    CMap DO(dout + static_cast<std::int64_t>(b) * nq * dv, nq, dv);
    MMap DS(ds, nq, nk);
    if (dv_ != nullptr) {
      MMap DV(dv_ + static_cast<std::int64_t>(b) * nk * dv, nk, dv);
      DV.noalias() = P.transpose() * DO;
    }
    // dP = dO V^T; dS = P * (dP - sum_j P dP) * scale
    DS.noalias() = DO * V.transpose();
    for (int i = 0; i < nq; ++i) {
      double dot = 0.0;
      for (int j = 0; j < nk; ++j) dot += static_cast<double>(P(i, j)) * DS(i, j);
      const float fd = static_cast<float>(dot);
      for (int j = 0; j < nk; ++j) DS(i, j) = P(i, j) * (DS(i, j) - fd) * scale;
    }
    if (dq != nullptr) {
      MMap DQ(dq + static_cast<std::int64_t>(b) * nq * dk, nq, dk);
      DQ.noalias() = DS * K;
    }
    if (dkey != nullptr) {
      MMap DK(dkey + static_cast<std::int64_t>(b) * nk * dk, nk, dk);
      DK.noalias() = DS.transpose() * Q;
    }
  });
}

// ---- pooling, products, concat ----

void masked_mean(const float* x, const float* mask, int B, int n, int d, float* y) {
  for (int b = 0; b < B; ++b) {
    float* yb = y + static_cast<std::int64_t>(b) * d;
    std::memset(yb, 0, sizeof(float) * d);
    float cnt = 0.0f;
    for (int j = 0; j < n; ++j) {
      if (mask[b * n + j] == 0.0f) continue;
      cnt += 1.0f;
      const float* xj = x + (static_cast<std::int64_t>(b) * n + j) * d;
      for (int t = 0; t < d; ++t) yb[t] += xj[t];
    }
    if (cnt > 0.0f)
      for (int t = 0; t < d; ++t) yb[t] /= cnt;
  }
}

void masked_mean_backward(const float* dy, const float* mask, int B, int n, int d, float* dx,
                          bool accumulate) {
  for (int b = 0; b < B; ++b) {
    float cnt = 0.0f;
    for (int j = 0; j < n; ++j) cnt += mask[b * n + j] != 0.0f ? 1.0f : 0.0f;
    const float* dyb = dy + static_cast<std::int64_t>(b) * d;
    for (int j = 0; j < n; ++j) {
      float* dxj = dx + (static_cast<std::int64_t>(b) * n + j) * d;
      const bool on = mask[b * n + j] != 0.0f;
      for (int t = 0; t < d; ++t) {
        const float gval = on ? dyb[t] / cnt : 0.0f;
        dxj[t] = accumulate ? dxj[t] + gval : gval;
      }
    }
  }
}

void hadamard(const float* a, const float* b, std::int64_t n, float* y) {
  for (std::int64_t i = 0; i < n; ++i) y[i] = a[i] * b[i];
}

void hadamard_backward(const float* a, const float* b, const float* dy, std::int64_t n, float* da,
                       float* db) {
  for (std::int64_t i = 0; i < n; ++i) {
    if (da != nullptr) da[i] += dy[i] * b[i];
    if (db != nullptr) db[i] += dy[i] * a[i];
  }
}

void concat_rows(const float* const* parts, const int* widths, int nparts, int rows, float* y) {
  int total = 0;
  for (int i = 0; i < nparts; ++i) total += widths[i];
  for (int r = 0; r < rows; ++r) {
    float* yr = y + static_cast<std::int64_t>(r) * total;
    for (int i = 0; i < nparts; ++i) {
      std::memcpy(yr, parts[i] + static_cast<std::int64_t>(r) * widths[i],
                  sizeof(float) * widths[i]);
      yr += widths[i];
    }
  }
}

void split_rows_grad(const float* dy, float* const* parts_grad, const int* widths, int nparts,
                     int rows, bool accumulate) {
  int total = 0;
  for (int i = 0; i < nparts; ++i) total += widths[i];
  for (int r = 0; r < rows; ++r) {
    const float* dr = dy + static_cast<std::int64_t>(r) * total;
    for (int i = 0; i < nparts; ++i) {
      if (parts_grad[i] != nullptr) {
        float* g = parts_grad[i] + static_cast<std::int64_t>(r) * widths[i];
        if (accumulate)
          for (int t = 0; t < widths[i]; ++t) g[t] += dr[t];
        else
          std::memcpy(g, dr, sizeof(float) * widths[i]);
      }
      dr += widths[i];
    }
  }
}

}  // namespace nets
