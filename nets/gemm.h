// Row-major products over Eigen for the layers, chunked so that Eigen's packing buffers
// stay on the stack, and split over a ThreadPool without changing a single bit.
//
//   nets::gemm_xwt(pool, x, w, y, m, k, n, /*accumulate=*/true);   // Y += X W^T
//   nets::RowSplit s = nets::split_rows(m, k * n, nets::pool_threads(pool));
//   for (int t = 0; t < s.tasks(); ++t) { s.range(t, &r0, &r1); gemm_xwt_rows(...); }
//
// Why the bits do not depend on the thread count (docs/nets.md "Threads"): every product is
// cut into the same calls of at most 512 x 512 outputs as in a single-threaded run, and a
// thread only ever takes a sub-range of one call's output rows whose start is a multiple of
// 4 from the call's start, at least kMinTaskRows long, with the call's last rows always in
// its last part. Eigen computes a row-major Y = X W^T as the column-major Y^T = W X^T, so
// our rows are its right-hand columns: its kernels take them 4 at a time (nr = 4) from the
// call's start and the remainder one by one at the end, and each output element's sum runs
// over k in the same kc blocks (which depend on k alone, with the pinned cache sizes). A
// sub-range aligned like that sends every element through the same kernel and the same
// fused multiply-adds, in the same order. Parts of at least 32 rows also keep every call
// on the general product path (Eigen switches to a matrix-vector product for one row and
// to a coefficient-wise product when rows + cols + depth < 20). Reductions over rows (a
// weight gradient's sum over the batch, a bias gradient) are never split: their outputs are.
// tests/nets/gemm_test.cc compares split and unsplit products bit for bit.
#pragma once

#include <cstdint>

#include "nets/thread_pool.h"

namespace nets {

// Output rows (and columns) per Eigen call: Eigen packs a whole mc x kc panel of the left
// operand and kc x nc of the right; 512 bounds each to 512 x ~288 floats (~0.6 MB).
inline constexpr std::int64_t kGemmChunk = 512;
// Smallest part of a call's rows given to one task (a multiple of 4; see above).
inline constexpr std::int64_t kMinTaskRows = 32;
// Multiply-adds below which a part is not worth a thread hand-off (~10 us of work).
inline constexpr double kMinTaskMacs = 65536;
// The threshold in use (kMinTaskMacs unless set). Tests set 0 so that the small networks
// of unit tests split every product that can be split; it never changes a result.
void set_min_task_macs(double macs);
double min_task_macs();

// The rows [0, m) of a product cut into tasks: blocks of kGemmChunk rows, each block into
// parts (at most `threads`) whose boundaries are multiples of 4 from the block's start.
struct RowSplit {
  std::int64_t m = 0;
  int blocks = 0;
  int parts_full = 1;  // parts per full block
  int parts_last = 1;  // parts of the last block (which may be shorter)
  int tasks() const { return (blocks - 1) * parts_full + parts_last; }
  void range(int task, std::int64_t* r0, std::int64_t* r1) const;
};
// macs_per_row: multiply-adds per output row (k * n for Y = X W^T). min_rows: the smallest
// part (a multiple of 4); a weight gradient, whose depth is the batch, may use 8.
RowSplit split_rows(std::int64_t m, double macs_per_row, int threads,
                    std::int64_t min_rows = kMinTaskRows);
// Smallest part of a weight gradient's rows: its depth (the batch rows) keeps Eigen on the
// general product path; 8 still avoids the one-row matrix-vector path.
inline constexpr std::int64_t kMinGradRows = 8;

// Serial kernels on output rows [r0, r1) (a range of a RowSplit of the same product).
// Y[m, n] (+)= X[m, k] W[n, k]^T
void gemm_xwt_rows(const float* x, const float* w, float* y, std::int64_t k, std::int64_t n,
                   std::int64_t r0, std::int64_t r1, bool accumulate);
// DX[m, k] (+)= DY[m, n] W[n, k]
void gemm_dyw_rows(const float* dy, const float* w, float* dx, std::int64_t n, std::int64_t k,
                   std::int64_t r0, std::int64_t r1, bool accumulate);
// DW[n, k] += DY[m, n]^T X[m, k] on rows [r0, r1) of DW (a RowSplit of n, not of m).
void gemm_dytx_rows(const float* dy, const float* x, float* dw, std::int64_t m, std::int64_t n,
                    std::int64_t k, std::int64_t r0, std::int64_t r1);

// Only some rows of a product needed (e.g. the Q_int head on present objects): the rows r
// with need[r] != 0 covered by ranges cut as the single-threaded product cuts its calls, so
// each computed row gets exactly its bits in the whole product. Each range lies in one
// kGemmChunk block, starts at a multiple of 4 from it and ends at one (or at the block's end),
// and is at least min_rows long (or the whole block); adjacent ranges are merged. `out` holds
// at least max_row_ranges(m) entries; returns how many it wrote.
struct RowRange {
  std::int64_t r0 = 0, r1 = 0;
};
inline std::int64_t max_row_ranges(std::int64_t m) {
  return m / 4 + m / kGemmChunk + 2;
}
// min_rows for a layer of `in` inputs and `out` outputs: 4, or more where Eigen would switch
// to its coefficient-wise product (rows + cols + depth < 20).
std::int64_t min_range_rows(std::int64_t in, std::int64_t out);
int needed_row_ranges(const float* need, std::int64_t m, std::int64_t min_rows, RowRange* out);

// The rows of such ranges gathered: copied one range after another into consecutive rows,
// so that a layer multiplies them in a few calls rather than one per range (each call packs
// the weights again). The calls are made of whole ranges, at most kGemmChunk rows each.
// Every range starts at a multiple of 4 from its block's start and ends at one, except at the
// end of the last (shorter) block, which is the last range: so each gathered row lies at the
// same offset mod 4 from its call's start as from its block's, a misaligned end stays at its
// call's end, and each row keeps the bits of the whole product. A range shorter than
// min_rows (a whole short last block, where Eigen may take its matrix-vector or
// coefficient-wise path) is a call of its own, as it is in the whole product.
std::int64_t gathered_rows(const RowRange* ranges, int n);
void gather_rows(const float* x, std::int64_t width, const RowRange* ranges, int n, float* xg);
// The inverse: gathered rows back to their places in [0, rows); every other row is set to 0.
void scatter_rows(const float* xg, std::int64_t width, const RowRange* ranges, int n,
                  std::int64_t rows, float* x);
// f(first gathered row, rows) for each call, in order (min_rows: needed_row_ranges').
template <typename F>
void for_each_gathered_call(const RowRange* ranges, int n, std::int64_t min_rows, F&& f) {
  std::int64_t start = 0, len = 0;
  for (int i = 0; i < n; ++i) {
    const std::int64_t r = ranges[i].r1 - ranges[i].r0;
    // a short range (only ever the last) neither joins a call nor is joined
    if (len > 0 && (len + r > kGemmChunk || r < min_rows || len < min_rows)) {
      f(start, len);
      start += len;
      len = 0;
    }
    len += r;
  }
  if (len > 0) f(start, len);
}

// Whole products, split over pool (nullptr: this thread).
void gemm_xwt(ThreadPool* pool, const float* x, const float* w, float* y, std::int64_t m,
              std::int64_t k, std::int64_t n, bool accumulate);
void gemm_dyw(ThreadPool* pool, const float* dy, const float* w, float* dx, std::int64_t m,
              std::int64_t n, std::int64_t k, bool accumulate);
void gemm_dytx(ThreadPool* pool, const float* dy, const float* x, float* dw, std::int64_t m,
               std::int64_t n, std::int64_t k);

// db[n] += sum over rows of DY[m, n] (one thread: a reduction over rows).
void sum_rows(const float* dy, std::int64_t m, std::int64_t n, float* db);

}  // namespace nets
