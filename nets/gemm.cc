#include "nets/gemm.h"

// Eigen's GEMM packs blocks of its operands into buffers it allocates per product: on the
// stack (alloca) up to EIGEN_STACK_ALLOCATION_LIMIT bytes (2 MB, set for every file in
// CMakeLists.txt), on the heap past it. Every product here is at most kGemmChunk x
// kGemmChunk outputs, which keeps each block under ~1.1 MB, so no product touches the heap
// (tests/nets/models_test.cc proves it with AllocGuard, at 1 and 2 threads).
#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cstring>

namespace nets {

namespace {

using MatR = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using CMap = Eigen::Map<const MatR, Eigen::Unaligned>;
using MMap = Eigen::Map<MatR, Eigen::Unaligned>;
using MVec = Eigen::Map<Eigen::VectorXf, Eigen::Unaligned>;

std::atomic<double> g_min_task_macs{kMinTaskMacs};

int parts_of(std::int64_t rows, double macs_per_row, int threads, std::int64_t min_rows) {
  if (threads <= 1) return 1;
  std::int64_t p = std::min<std::int64_t>(threads, rows / min_rows);
  const double min_macs = g_min_task_macs.load(std::memory_order_relaxed);
  if (min_macs > 0)
    p = std::min<std::int64_t>(p, static_cast<std::int64_t>(rows * macs_per_row / min_macs));
  return static_cast<int>(std::max<std::int64_t>(p, 1));
}

}  // namespace

void set_min_task_macs(double macs) {
  g_min_task_macs.store(macs, std::memory_order_relaxed);
}
double min_task_macs() {
  return g_min_task_macs.load(std::memory_order_relaxed);
}

RowSplit split_rows(std::int64_t m, double macs_per_row, int threads, std::int64_t min_rows) {
  RowSplit s;
  s.m = m;
  s.blocks = static_cast<int>((m + kGemmChunk - 1) / kGemmChunk);
  if (s.blocks == 0) return s;  // tasks() == 0
  s.parts_full = parts_of(std::min(m, kGemmChunk), macs_per_row, threads, min_rows);
  s.parts_last = parts_of(m - (s.blocks - 1) * kGemmChunk, macs_per_row, threads, min_rows);
  return s;
}

void RowSplit::range(int task, std::int64_t* r0, std::int64_t* r1) const {
  int b, j, p;
  if (task < (blocks - 1) * parts_full) {
    b = task / parts_full;
    j = task % parts_full;
    p = parts_full;
  } else {
    b = blocks - 1;
    j = task - (blocks - 1) * parts_full;
    p = parts_last;
  }
  const std::int64_t base = b * kGemmChunk, rows = std::min(kGemmChunk, m - base);
  // boundaries at multiples of 4 from the block's start; the block's tail in its last part
  *r0 = base + ((j * rows / p) & ~std::int64_t{3});
  *r1 = j + 1 == p ? base + rows : base + (((j + 1) * rows / p) & ~std::int64_t{3});
}

std::int64_t min_range_rows(std::int64_t in, std::int64_t out) {
  const std::int64_t lazy = 20 - in - out;  // Eigen: rows + cols + depth < 20 is coefficient-wise
  return std::max<std::int64_t>(4, (lazy + 3) & ~std::int64_t{3});
}

int needed_row_ranges(const float* need, std::int64_t m, std::int64_t min_rows, RowRange* out) {
  int n = 0;
  for (std::int64_t base = 0; base < m; base += kGemmChunk) {
    const std::int64_t end = std::min(m, base + kGemmChunk);
    const int first = n;
    for (std::int64_t g = base; g < end; g += 4) {
      const std::int64_t ge = std::min(end, g + 4);
      bool any = false;
      for (std::int64_t r = g; r < ge; ++r) any = any || need[r] != 0.0f;
      if (!any) continue;
      if (n > first && out[n - 1].r1 == g)
        out[n - 1].r1 = ge;
      else
        out[n++] = RowRange{g, ge};
    }
    // lengthen short ranges: forward by whole groups to the block's end, then backward
    for (int i = first; i < n; ++i) {
      RowRange& r = out[i];
      if (r.r1 - r.r0 < min_rows) r.r1 = std::min(end, r.r0 + ((min_rows + 3) & ~std::int64_t{3}));
      if (r.r1 - r.r0 < min_rows) r.r0 = std::max(base, (r.r1 - min_rows) & ~std::int64_t{3});
      if (r.r0 < base) r.r0 = base;
    }
    // merge ranges that now overlap or touch (ranges stay ordered by start)
    int w = first;
    for (int i = first; i < n; ++i) {
      if (w > first && out[i].r0 <= out[w - 1].r1)
        out[w - 1].r1 = std::max(out[w - 1].r1, out[i].r1);
      else
        out[w++] = out[i];
    }
    n = w;
  }
  return n;
}

std::int64_t gathered_rows(const RowRange* ranges, int n) {
  std::int64_t total = 0;
  for (int i = 0; i < n; ++i) total += ranges[i].r1 - ranges[i].r0;
  return total;
}

void gather_rows(const float* x, std::int64_t width, const RowRange* ranges, int n, float* xg) {
  for (int i = 0; i < n; ++i) {
    const std::int64_t count = (ranges[i].r1 - ranges[i].r0) * width;
    std::memcpy(xg, x + ranges[i].r0 * width, sizeof(float) * count);
    xg += count;
  }
}

void scatter_rows(const float* xg, std::int64_t width, const RowRange* ranges, int n,
                  std::int64_t rows, float* x) {
  std::int64_t done = 0;
  for (int i = 0; i <= n; ++i) {
    const std::int64_t r0 = i < n ? ranges[i].r0 : rows;
    if (r0 > done) std::memset(x + done * width, 0, sizeof(float) * (r0 - done) * width);
    if (i == n) break;
    const std::int64_t count = (ranges[i].r1 - r0) * width;
    std::memcpy(x + r0 * width, xg, sizeof(float) * count);
    xg += count;
    done = ranges[i].r1;
  }
}

void gemm_xwt_rows(const float* x, const float* w, float* y, std::int64_t k, std::int64_t n,
                   std::int64_t r0, std::int64_t r1, bool accumulate) {
  CMap W(w, n, k);
  CMap X(x + r0 * k, r1 - r0, k);
  MMap Y(y + r0 * n, r1 - r0, n);
  for (std::int64_t j0 = 0; j0 < n; j0 += kGemmChunk) {
    const std::int64_t cols = std::min(kGemmChunk, n - j0);
    if (accumulate)
      Y.middleCols(j0, cols).noalias() += X * W.middleRows(j0, cols).transpose();
    else
      Y.middleCols(j0, cols).noalias() = X * W.middleRows(j0, cols).transpose();
  }
}

void gemm_dyw_rows(const float* dy, const float* w, float* dx, std::int64_t n, std::int64_t k,
                   std::int64_t r0, std::int64_t r1, bool accumulate) {
  CMap W(w, n, k);
  CMap DY(dy + r0 * n, r1 - r0, n);
  MMap DX(dx + r0 * k, r1 - r0, k);
  for (std::int64_t j0 = 0; j0 < k; j0 += kGemmChunk) {
    const std::int64_t cols = std::min(kGemmChunk, k - j0);
    if (accumulate)
      DX.middleCols(j0, cols).noalias() += DY * W.middleCols(j0, cols);
    else
      DX.middleCols(j0, cols).noalias() = DY * W.middleCols(j0, cols);
  }
}

void gemm_dytx_rows(const float* dy, const float* x, float* dw, std::int64_t m, std::int64_t n,
                    std::int64_t k, std::int64_t r0, std::int64_t r1) {
  CMap DY(dy, m, n);
  CMap X(x, m, k);
  MMap DW(dw, n, k);
  for (std::int64_t j0 = 0; j0 < k; j0 += kGemmChunk) {
    const std::int64_t cols = std::min(kGemmChunk, k - j0);
    DW.block(r0, j0, r1 - r0, cols).noalias() +=
        DY.middleCols(r0, r1 - r0).transpose() * X.middleCols(j0, cols);
  }
}

void gemm_xwt(ThreadPool* pool, const float* x, const float* w, float* y, std::int64_t m,
              std::int64_t k, std::int64_t n, bool accumulate) {
  const RowSplit s = split_rows(m, static_cast<double>(k) * n, pool_threads(pool));
  parallel_for(pool, s.tasks(), [&](int t, int) {
    std::int64_t r0, r1;
    s.range(t, &r0, &r1);
    gemm_xwt_rows(x, w, y, k, n, r0, r1, accumulate);
  });
}

void gemm_dyw(ThreadPool* pool, const float* dy, const float* w, float* dx, std::int64_t m,
              std::int64_t n, std::int64_t k, bool accumulate) {
  const RowSplit s = split_rows(m, static_cast<double>(n) * k, pool_threads(pool));
  parallel_for(pool, s.tasks(), [&](int t, int) {
    std::int64_t r0, r1;
    s.range(t, &r0, &r1);
    gemm_dyw_rows(dy, w, dx, n, k, r0, r1, accumulate);
  });
}

void gemm_dytx(ThreadPool* pool, const float* dy, const float* x, float* dw, std::int64_t m,
               std::int64_t n, std::int64_t k) {
  const RowSplit s = split_rows(n, static_cast<double>(m) * k, pool_threads(pool), kMinGradRows);
  parallel_for(pool, s.tasks(), [&](int t, int) {
    std::int64_t r0, r1;
    s.range(t, &r0, &r1);
    gemm_dytx_rows(dy, x, dw, m, n, k, r0, r1);
  });
}

void sum_rows(const float* dy, std::int64_t m, std::int64_t n, float* db) {
  CMap DY(dy, m, n);
  MVec b(db, n);
  b.noalias() += DY.colwise().sum().transpose();
}

}  // namespace nets
