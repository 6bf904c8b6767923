#include "nets/gemm.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstring>
#include <vector>

#include "engine/fingerprint.h"
#include "engine/rng.h"

namespace {

using MatR = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using CMap = Eigen::Map<const MatR, Eigen::Unaligned>;
using MMap = Eigen::Map<MatR, Eigen::Unaligned>;

std::vector<float> random_floats(std::size_t n, std::uint64_t seed) {
  engine::Rng rng = engine::Rng::from_seed(seed);
  std::vector<float> v(n);
  for (float& x : v) x = rng.uniform01f() * 2.0f - 1.0f;
  return v;
}

// The single-threaded products as the layers computed them before the pool existed: one
// Eigen call per 512 x 512 block of outputs. The goldens were made with these.
void reference_xwt(const float* x, const float* w, float* y, std::int64_t m, std::int64_t k,
                   std::int64_t n) {
  CMap W(w, n, k);
  for (std::int64_t i0 = 0; i0 < m; i0 += 512) {
    const std::int64_t rows = std::min<std::int64_t>(512, m - i0);
    CMap X(x + i0 * k, rows, k);
    MMap Y(y + i0 * n, rows, n);
    for (std::int64_t j0 = 0; j0 < n; j0 += 512) {
      const std::int64_t cols = std::min<std::int64_t>(512, n - j0);
      Y.middleCols(j0, cols).noalias() += X * W.middleRows(j0, cols).transpose();
    }
  }
}
void reference_dytx(const float* dy, const float* x, float* dw, std::int64_t m, std::int64_t n,
                    std::int64_t k) {
  CMap DY(dy, m, n);
  CMap X(x, m, k);
  MMap DW(dw, n, k);
  for (std::int64_t i0 = 0; i0 < n; i0 += 512) {
    const std::int64_t rows = std::min<std::int64_t>(512, n - i0);
    for (std::int64_t j0 = 0; j0 < k; j0 += 512) {
      const std::int64_t cols = std::min<std::int64_t>(512, k - j0);
      DW.block(i0, j0, rows, cols).noalias() +=
          DY.middleCols(i0, rows).transpose() * X.middleCols(j0, cols);
    }
  }
}
void reference_dyw(const float* dy, const float* w, float* dx, std::int64_t m, std::int64_t n,
                   std::int64_t k) {
  CMap W(w, n, k);
  for (std::int64_t i0 = 0; i0 < m; i0 += 512) {
    const std::int64_t rows = std::min<std::int64_t>(512, m - i0);
    CMap DY(dy + i0 * n, rows, n);
    MMap DX(dx + i0 * k, rows, k);
    for (std::int64_t j0 = 0; j0 < k; j0 += 512) {
      const std::int64_t cols = std::min<std::int64_t>(512, k - j0);
      DX.middleCols(j0, cols).noalias() = DY * W.middleCols(j0, cols);
    }
  }
}

struct Shape {
  std::int64_t m, k, n;
};

// The layer shapes of both presets at batch 50 (rows: batch, objects x batch, conv
// positions x images) and shapes chosen to hit every remainder of Eigen's kernels
// (rows % 4, columns % 24 / 16 / 8 / 4 / 1, one output column, k past the 288 kc block).
std::vector<Shape> shapes() {
  std::vector<Shape> s = {
      {50, 2592, 256}, {1000, 512, 128},  {1000, 1792, 128}, {1000, 128, 128},  {1000, 128, 8},
      {50, 1280, 128}, {50, 6, 64},       {4050, 256, 32},   {16000, 16, 16},   {1000, 64, 32},
      {50, 3136, 512}, {1000, 1024, 512}, {2450, 576, 64},   {1000, 1792, 256}, {50, 768, 64},
      {997, 301, 1},   {515, 29, 37},     {771, 290, 23},    {130, 577, 13},    {66, 7, 5},
      {1025, 33, 100}, {37, 600, 9},      {513, 12, 4},      {99, 1, 3},        {600, 40, 530},
  };
  engine::Rng rng = engine::Rng::from_seed(25);
  for (int i = 0; i < 20; ++i)
    s.push_back({1 + static_cast<std::int64_t>(rng.below(1200)),
                 1 + static_cast<std::int64_t>(rng.below(400)),
                 1 + static_cast<std::int64_t>(rng.below(90))});
  return s;
}

TEST(Gemm, SplitProductsAreBitIdenticalToTheSingleThreadedOnes) {
  engine::pin_eigen_cache_sizes();
  nets::ThreadPool pool2(2), pool3(3);
  nets::ThreadPool* pools[] = {nullptr, &pool2, &pool3};
  int split_calls = 0;
  for (const Shape& sh : shapes()) {
    const std::int64_t m = sh.m, k = sh.k, n = sh.n;
    const std::vector<float> x = random_floats(m * k, 1), w = random_floats(n * k, 2),
                             dy = random_floats(m * n, 3), y0 = random_floats(m * n, 4),
                             dw0 = random_floats(n * k, 5);
    std::vector<float> ref_y = y0, ref_dw = dw0, ref_dx(m * k);
    reference_xwt(x.data(), w.data(), ref_y.data(), m, k, n);
    reference_dytx(dy.data(), x.data(), ref_dw.data(), m, n, k);
    reference_dyw(dy.data(), w.data(), ref_dx.data(), m, n, k);
    for (nets::ThreadPool* pool : pools) {
      std::vector<float> y = y0, dw = dw0, dx(m * k, 7.0f);
      nets::gemm_xwt(pool, x.data(), w.data(), y.data(), m, k, n, true);
      nets::gemm_dytx(pool, dy.data(), x.data(), dw.data(), m, n, k);
      nets::gemm_dyw(pool, dy.data(), w.data(), dx.data(), m, n, k, false);
      const int threads = nets::pool_threads(pool);
      ASSERT_EQ(std::memcmp(y.data(), ref_y.data(), sizeof(float) * y.size()), 0)
          << "Y = X W^T, m " << m << " k " << k << " n " << n << " threads " << threads;
      ASSERT_EQ(std::memcmp(dw.data(), ref_dw.data(), sizeof(float) * dw.size()), 0)
          << "DW += DY^T X, m " << m << " k " << k << " n " << n << " threads " << threads;
      ASSERT_EQ(std::memcmp(dx.data(), ref_dx.data(), sizeof(float) * dx.size()), 0)
          << "DX = DY W, m " << m << " k " << k << " n " << n << " threads " << threads;
      if (threads > 1 && nets::split_rows(m, static_cast<double>(k) * n, threads).tasks() >
                             nets::split_rows(m, static_cast<double>(k) * n, 1).tasks())
        ++split_calls;
    }
  }
  EXPECT_GT(split_calls, 40);  // the comparison did exercise split products
}

TEST(Gemm, RowSplitsCoverEveryRowOnceOnAlignedBoundaries) {
  for (std::int64_t m : {0, 1, 31, 64, 65, 511, 512, 513, 1000, 4097}) {
    for (int threads : {1, 2, 3, 8}) {
      const nets::RowSplit s = nets::split_rows(m, 1e6, threads);
      std::int64_t next = 0;
      for (int t = 0; t < s.tasks(); ++t) {
        std::int64_t r0, r1;
        s.range(t, &r0, &r1);
        EXPECT_EQ(r0, next);
        EXPECT_GT(r1, r0);
        EXPECT_EQ(r0 % nets::kGemmChunk % 4, 0);  // aligned within its 512-row call
        EXPECT_EQ(r0 / nets::kGemmChunk, (r1 - 1) / nets::kGemmChunk);  // inside one call
        if (r1 % nets::kGemmChunk != 0 && r1 != m) {
          EXPECT_GE(r1 - r0, nets::kMinTaskRows - 3);
        }
        next = r1;
      }
      EXPECT_EQ(next, m);
      if (threads == 1) {
        EXPECT_EQ(s.tasks(), (m + 511) / 512);
      }
    }
  }
}

// Rows computed on needed_row_ranges only (the Q_int head on present objects) carry the bits
// of the whole product, for masks from dense to one row in twenty, and every needed row is
// covered by a range that follows the cut's rules. So do they gathered (gather_rows), in the
// calls of whole ranges and their thread parts, scattered back with every other row 0.
TEST(Gemm, NeededRowRangesGiveTheWholeProductsBits) {
  engine::pin_eigen_cache_sizes();
  const double saved_min_macs = nets::min_task_macs();
  nets::set_min_task_macs(0);  // split every call that can be split
  int split_calls = 0;
  engine::Rng rng = engine::Rng::from_seed(26);
  int compared = 0;
  for (const Shape& sh : shapes()) {
    const std::int64_t m = sh.m, k = sh.k, n = sh.n;
    const std::vector<float> x = random_floats(m * k, 1), w = random_floats(n * k, 2);
    std::vector<float> ref(m * n, 0.0f);
    reference_xwt(x.data(), w.data(), ref.data(), m, k, n);
    const std::int64_t min_rows = nets::min_range_rows(k, n);
    for (std::uint64_t density : {1u, 3u, 10u, 20u}) {
      std::vector<float> need(m);
      for (float& v : need) v = rng.below(density) == 0 ? 1.0f : 0.0f;
      std::vector<nets::RowRange> ranges(nets::max_row_ranges(m));
      const int nr = nets::needed_row_ranges(need.data(), m, min_rows, ranges.data());
      std::vector<float> y(m * n, 0.0f);
      std::vector<char> covered(m, 0);
      for (int i = 0; i < nr; ++i) {
        const nets::RowRange r = ranges[i];
        const std::int64_t base = r.r0 / nets::kGemmChunk * nets::kGemmChunk;
        const std::int64_t end = std::min(m, base + nets::kGemmChunk);
        ASSERT_LT(r.r0, r.r1);
        ASSERT_LE(r.r1, end);  // inside one call
        ASSERT_EQ((r.r0 - base) % 4, 0);
        ASSERT_TRUE((r.r1 - base) % 4 == 0 || r.r1 == end);
        ASSERT_TRUE(r.r1 - r.r0 >= min_rows || (r.r0 == base && r.r1 == end));
        if (i > 0) {
          ASSERT_GE(r.r0, ranges[i - 1].r1);  // ordered, disjoint
        }
        nets::gemm_xwt_rows(x.data(), w.data(), y.data(), k, n, r.r0, r.r1, true);
        for (std::int64_t j = r.r0; j < r.r1; ++j) covered[j] = 1;
      }
      // the same rows gathered, multiplied in calls of whole ranges (each split into the
      // parts of 1 and of 3 threads), and scattered back
      const std::int64_t g = nets::gathered_rows(ranges.data(), nr);
      std::vector<float> xg(std::max<std::int64_t>(g, 1) * k);
      nets::gather_rows(x.data(), k, ranges.data(), nr, xg.data());
      std::vector<std::vector<float>> scattered;
      for (const int threads : {1, 3}) {
        std::vector<float> yg(std::max<std::int64_t>(g, 1) * n, 0.0f);
        std::int64_t next = 0;
        nets::for_each_gathered_call(
            ranges.data(), nr, min_rows, [&](std::int64_t start, std::int64_t len) {
              EXPECT_EQ(start, next);
              EXPECT_LE(len, nets::kGemmChunk);
              next = start + len;
              const nets::RowSplit s = nets::split_rows(len, static_cast<double>(k) * n, threads);
              if (s.tasks() > 1) ++split_calls;
              for (int t = 0; t < s.tasks(); ++t) {
                std::int64_t r0, r1;
                s.range(t, &r0, &r1);
                nets::gemm_xwt_rows(xg.data(), w.data(), yg.data(), k, n, start + r0, start + r1,
                                    true);
              }
            });
        EXPECT_EQ(next, g);
        scattered.emplace_back(m * n, 1.0f);
        nets::scatter_rows(yg.data(), n, ranges.data(), nr, m, scattered.back().data());
      }
      for (std::int64_t j = 0; j < m; ++j) {
        if (!covered[j]) {
          for (const auto& ys : scattered)
            for (std::int64_t c = 0; c < n; ++c) ASSERT_EQ(ys[j * n + c], 0.0f) << "row " << j;
        }
        if (need[j] == 0.0f) continue;
        ASSERT_TRUE(covered[j]) << "row " << j << " of " << m;
        ASSERT_EQ(std::memcmp(&y[j * n], &ref[j * n], sizeof(float) * n), 0)
            << "row " << j << ", m " << m << " k " << k << " n " << n << " density " << density;
        for (const auto& ys : scattered)
          ASSERT_EQ(std::memcmp(&ys[j * n], &ref[j * n], sizeof(float) * n), 0)
              << "gathered row " << j << ", m " << m << " k " << k << " n " << n << " density "
              << density;
        ++compared;
      }
    }
  }
  nets::set_min_task_macs(saved_min_macs);
  EXPECT_GT(compared, 10000);
  EXPECT_GT(split_calls, 20);
}

}  // namespace
