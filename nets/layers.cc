#include "nets/layers.h"

// Eigen's GEMM packs blocks of its operands into buffers it allocates per product: on the
// stack (alloca) up to EIGEN_STACK_ALLOCATION_LIMIT bytes (2 MB, set for every file in
// CMakeLists.txt), on the heap past it. Every product here goes through the chunked
// helpers below, which keep each block under ~1.1 MB, so no product touches the heap
// (tests/nets/models_test.cc proves it with AllocGuard).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "engine/detmath.h"

namespace nets {

namespace {

using MatR = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using CMap = Eigen::Map<const MatR, Eigen::Unaligned>;
using MMap = Eigen::Map<MatR, Eigen::Unaligned>;
using CVec = Eigen::Map<const Eigen::VectorXf, Eigen::Unaligned>;
using MVec = Eigen::Map<Eigen::VectorXf, Eigen::Unaligned>;

// im2col for NHWC images [n0..n0+cn) -> cols [cn*hout*wout, k*k*cin], zero padding.
void im2col(const Conv2d& c, const float* x, int cn, float* cols) {
  const int kc = c.k * c.cin;
  const std::int64_t row_len = static_cast<std::int64_t>(c.k) * kc;
  float* out = cols;
  for (int i = 0; i < cn; ++i) {
    const float* img = x + static_cast<std::int64_t>(i) * c.hin * c.win * c.cin;
    for (int oy = 0; oy < c.hout; ++oy) {
      for (int ox = 0; ox < c.wout; ++ox) {
        const int iy0 = oy * c.stride - c.pad, ix0 = ox * c.stride - c.pad;
        for (int ky = 0; ky < c.k; ++ky) {
          float* dst = out + ky * kc;
          const int iy = iy0 + ky;
          if (iy < 0 || iy >= c.hin) {
            std::memset(dst, 0, sizeof(float) * kc);
            continue;
          }
          if (ix0 >= 0 && ix0 + c.k <= c.win) {
            std::memcpy(dst, img + (static_cast<std::int64_t>(iy) * c.win + ix0) * c.cin,
                        sizeof(float) * kc);
            continue;
          }
          for (int kx = 0; kx < c.k; ++kx) {
            const int ix = ix0 + kx;
            if (ix < 0 || ix >= c.win)
              std::memset(dst + kx * c.cin, 0, sizeof(float) * c.cin);
            else
              std::memcpy(dst + kx * c.cin,
                          img + (static_cast<std::int64_t>(iy) * c.win + ix) * c.cin,
                          sizeof(float) * c.cin);
          }
        }
        out += row_len;
      }
    }
  }
}

// col2im: adds cols back into dx (which the caller zeroed).
void col2im(const Conv2d& c, const float* cols, int cn, float* dx) {
  const int kc = c.k * c.cin;
  const std::int64_t row_len = static_cast<std::int64_t>(c.k) * kc;
  const float* src = cols;
  for (int i = 0; i < cn; ++i) {
    float* img = dx + static_cast<std::int64_t>(i) * c.hin * c.win * c.cin;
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
}

// Rows (and columns) per GEMM call: Eigen packs a whole mc x kc panel of the left operand
// and kc x nc of the right; chunks of 512 bound them to 512 x ~288 floats (~0.6 MB) each.
constexpr std::int64_t kGemmChunk = 512;

// Y[m, n] (+)= X[m, k] * W[n, k]^T, chunked over rows of X.
void gemm_xwt(const float* x, const float* w, float* y, std::int64_t m, std::int64_t k,
              std::int64_t n, bool accumulate) {
  CMap W(w, n, k);
  for (std::int64_t i0 = 0; i0 < m; i0 += kGemmChunk) {
    const std::int64_t rows = std::min(kGemmChunk, m - i0);
    CMap X(x + i0 * k, rows, k);
    MMap Y(y + i0 * n, rows, n);
    for (std::int64_t j0 = 0; j0 < n; j0 += kGemmChunk) {
      const std::int64_t cols = std::min(kGemmChunk, n - j0);
      if (accumulate)
        Y.middleCols(j0, cols).noalias() += X * W.middleRows(j0, cols).transpose();
      else
        Y.middleCols(j0, cols).noalias() = X * W.middleRows(j0, cols).transpose();
    }
  }
}

// DX[m, k] (+)= DY[m, n] * W[n, k], chunked over rows of DY and columns of W.
void gemm_dyw(const float* dy, const float* w, float* dx, std::int64_t m, std::int64_t n,
              std::int64_t k, bool accumulate) {
  CMap W(w, n, k);
  for (std::int64_t i0 = 0; i0 < m; i0 += kGemmChunk) {
    const std::int64_t rows = std::min(kGemmChunk, m - i0);
    CMap DY(dy + i0 * n, rows, n);
    MMap DX(dx + i0 * k, rows, k);
    for (std::int64_t j0 = 0; j0 < k; j0 += kGemmChunk) {
      const std::int64_t cols = std::min(kGemmChunk, k - j0);
      if (accumulate)
        DX.middleCols(j0, cols).noalias() += DY * W.middleCols(j0, cols);
      else
        DX.middleCols(j0, cols).noalias() = DY * W.middleCols(j0, cols);
    }
  }
}

// DW[n, k] += DY[m, n]^T * X[m, k], chunked over both output dimensions.
void gemm_dytx(const float* dy, const float* x, float* dw, std::int64_t m, std::int64_t n,
               std::int64_t k) {
  CMap DY(dy, m, n);
  CMap X(x, m, k);
  MMap DW(dw, n, k);
  for (std::int64_t i0 = 0; i0 < n; i0 += kGemmChunk) {
    const std::int64_t rows = std::min(kGemmChunk, n - i0);
    for (std::int64_t j0 = 0; j0 < k; j0 += kGemmChunk) {
      const std::int64_t cols = std::min(kGemmChunk, k - j0);
      DW.block(i0, j0, rows, cols).noalias() +=
          DY.middleCols(i0, rows).transpose() * X.middleCols(j0, cols);
    }
  }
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

void forward(const Params& p, const Linear& l, const float* x, int rows, float* y) {
  MMap Y(y, rows, l.out);
  CVec b(value(p, l.b), l.out);
  Y.rowwise() = b.transpose();
  gemm_xwt(x, value(p, l.w), y, rows, l.in, l.out, true);
}

void backward(Params& p, const Linear& l, const float* x, const float* dy, int rows, float* dx,
              bool accumulate) {
  CMap DY(dy, rows, l.out);
  MVec db(grad(p, l.b), l.out);
  gemm_dytx(dy, x, grad(p, l.w), rows, l.out, l.in);
  db.noalias() += DY.colwise().sum().transpose();
  if (dx != nullptr) gemm_dyw(dy, value(p, l.w), dx, rows, l.out, l.in, accumulate);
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
             arena::Arena& scratch) {
  const int kk = c.k * c.k * c.cin;
  const int pos = c.hout * c.wout;
  const int chunk = images_per_chunk(c);
  CVec b(value(p, c.b), c.cout);
  arena::Mark mark(scratch);
  float* cols = LK_ALLOC(scratch, float, static_cast<std::size_t>(std::min(chunk, n)) * pos * kk);
  for (int i0 = 0; i0 < n; i0 += chunk) {
    const int cn = std::min(chunk, n - i0);
    im2col(c, x + i0 * in_size(c), cn, cols);
    MMap Y(y + i0 * out_size(c), static_cast<std::int64_t>(cn) * pos, c.cout);
    Y.rowwise() = b.transpose();
    gemm_xwt(cols, value(p, c.w), Y.data(), static_cast<std::int64_t>(cn) * pos, kk, c.cout, true);
  }
}

void backward(Params& p, const Conv2d& c, const float* x, const float* dy, int n, float* dx,
              arena::Arena& scratch) {
  const int kk = c.k * c.k * c.cin;
  const int pos = c.hout * c.wout;
  const int chunk = images_per_chunk(c);
  MMap DW(grad(p, c.w), c.cout, kk);
  MVec db(grad(p, c.b), c.cout);
  arena::Mark mark(scratch);
  const std::size_t cap = static_cast<std::size_t>(std::min(chunk, n)) * pos * kk;
  float* cols = LK_ALLOC(scratch, float, cap);
  float* dcols = dx != nullptr ? LK_ALLOC(scratch, float, cap) : nullptr;
  if (dx != nullptr) std::memset(dx, 0, sizeof(float) * n * in_size(c));
  for (int i0 = 0; i0 < n; i0 += chunk) {
    const int cn = std::min(chunk, n - i0);
    const std::int64_t rows = static_cast<std::int64_t>(cn) * pos;
    im2col(c, x + i0 * in_size(c), cn, cols);
    CMap DY(dy + i0 * out_size(c), rows, c.cout);
    gemm_dytx(DY.data(), cols, DW.data(), rows, c.cout, kk);
    db.noalias() += DY.colwise().sum().transpose();
    if (dx != nullptr) {
      gemm_dyw(DY.data(), value(p, c.w), dcols, rows, c.cout, kk, false);
      col2im(c, dcols, cn, dx + i0 * in_size(c));
    }
  }
}

// ---- element-wise ----

void leaky_relu(float* x, std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i) x[i] = x[i] > 0.0f ? x[i] : x[i] * kLeakySlope;
}

void leaky_relu_backward(const float* y, float* dy, std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i) dy[i] = y[i] > 0.0f ? dy[i] : dy[i] * kLeakySlope;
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
                       int nq, int nk, int dk, int dv, float* probs, float* out) {
  const float scale = 1.0f / std::sqrt(static_cast<float>(dk));
  for (int b = 0; b < B; ++b) {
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
  }
}

void attention_backward(const float* q, const float* k, const float* v, const float* probs,
                        const float* dout, int B, int nq, int nk, int dk, int dv, float* dq,
                        float* dkey, float* dv_, arena::Arena& scratch) {
  const float scale = 1.0f / std::sqrt(static_cast<float>(dk));
  arena::Mark mark(scratch);
  float* ds = LK_ALLOC(scratch, float, static_cast<std::size_t>(nq) * nk);
  for (int b = 0; b < B; ++b) {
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
  }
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
