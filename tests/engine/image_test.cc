#include "engine/image.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "engine/raster.h"
#include "engine/rng.h"

namespace {

TEST(Image, GrayFromRgbUsesBt601IntegerWeights) {
  const std::uint8_t rgb[] = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255, 10, 20, 30};
  std::uint8_t g[5];
  engine::gray_from_rgb(rgb, 5, g);
  EXPECT_EQ(g[0], 77);   // (77*255 + 128) >> 8
  EXPECT_EQ(g[1], 149);  // (150*255 + 128) >> 8
  EXPECT_EQ(g[2], 29);
  EXPECT_EQ(g[3], 255);
  EXPECT_EQ(g[4], (77 * 10 + 150 * 20 + 29 * 30 + 128) >> 8);
}

TEST(Image, ConstantImageStaysConstantAtAnyScale) {
  std::vector<std::uint8_t> src(300 * 300, 137), dst(84 * 84);
  engine::resize_area(src.data(), 300, {0, 0, 300, 300}, dst.data(), 84, 84);
  for (auto v : dst) ASSERT_EQ(v, 137);
  std::vector<std::uint8_t> up(64 * 64);
  engine::resize_area(src.data(), 300, {10, 20, 7, 5}, up.data(), 64, 64);  // upscaling
  for (auto v : up) ASSERT_EQ(v, 137);
}

TEST(Image, IntegerFactorIsTheBlockMean) {
  // 4x4 -> 2x2: each output is the rounded mean of a 2x2 block
  const std::uint8_t src[16] = {0, 10, 100, 101, 20, 30, 102, 103, 255, 255, 1, 2, 255, 254, 3, 4};
  std::uint8_t dst[4];
  engine::resize_area(src, 4, {0, 0, 4, 4}, dst, 2, 2);
  EXPECT_EQ(dst[0], 15);   // (0+10+20+30)/4
  EXPECT_EQ(dst[1], 102);  // (100+101+102+103)/4 = 101.5 -> rounds half up
  EXPECT_EQ(dst[2], 255);  // 254.75
  EXPECT_EQ(dst[3], 3);    // 2.5 -> 3
}

TEST(Image, FractionalAreaWeightsPreserveTheMean) {
  // 300 -> 84 is not an integer factor; the mean brightness is preserved within rounding
  engine::Rng rng = engine::Rng::from_seed(3);
  std::vector<std::uint8_t> src(300 * 300), dst(84 * 84);
  for (auto& v : src) v = static_cast<std::uint8_t>(rng.below(256));
  engine::resize_area(src.data(), 300, {0, 0, 300, 300}, dst.data(), 84, 84);
  double ms = 0, md = 0;
  for (auto v : src) ms += v;
  for (auto v : dst) md += v;
  EXPECT_NEAR(ms / src.size(), md / dst.size(), 0.5);
}

TEST(Image, CropReadsOnlyTheRectangle) {
  std::vector<std::uint8_t> src(50 * 40, 0);
  for (int y = 10; y < 20; ++y)
    for (int x = 5; x < 25; ++x) src[y * 50 + x] = 200;
  std::uint8_t dst[32 * 32];
  engine::resize_area(src.data(), 50, {5, 10, 20, 10}, dst, 32, 32);
  for (auto v : dst) ASSERT_EQ(v, 200);
}

// Direct definition: each output is the rounded overlap-weighted mean of the source
// pixels, summed pixel by pixel and divided with '/' (no taps, no multiply-shift).
std::vector<std::uint8_t> reference_area(const std::vector<std::uint8_t>& src, int stride,
                                         engine::Rect r, int dw, int dh) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(dw) * dh);
  auto overlap = [](long a0, long a1, long b0, long b1) {
    const long lo = a0 > b0 ? a0 : b0, hi = a1 < b1 ? a1 : b1;
    return hi > lo ? hi - lo : 0;
  };
  const std::uint64_t total = static_cast<std::uint64_t>(r.w) * r.h;
  for (int i = 0; i < dh; ++i)
    for (int k = 0; k < dw; ++k) {
      std::uint64_t sum = 0;
      // a superset of the covered source pixels; overlap() weighs the rest zero
      const int j1 = static_cast<int>(std::min<long>(r.h - 1, long(i + 1) * r.h / dh));
      const int q1 = static_cast<int>(std::min<long>(r.w - 1, long(k + 1) * r.w / dw));
      for (int j = static_cast<int>(long(i) * r.h / dh); j <= j1; ++j) {
        const long wy = overlap(long(i) * r.h, long(i + 1) * r.h, long(j) * dh, long(j + 1) * dh);
        for (int q = static_cast<int>(long(k) * r.w / dw); q <= q1; ++q) {
          const long wx = overlap(long(k) * r.w, long(k + 1) * r.w, long(q) * dw, long(q + 1) * dw);
          sum += static_cast<std::uint64_t>(wx * wy) * src[(r.y + j) * stride + r.x + q];
        }
      }
      out[i * dw + k] = static_cast<std::uint8_t>((sum + total / 2) / total);
    }
  return out;
}

TEST(Image, MatchesTheDirectAreaDefinition) {
  // the frame's own sizes, random crops both ways, and the extremes of the tap count
  // (1024 columns into 1, 1 into 1024) and of the area (1024 x 1024 into 1 x 1)
  engine::Rng rng = engine::Rng::from_seed(11);
  struct Case {
    int sw, sh;
    engine::Rect r;
    int dw, dh;
  };
  std::vector<Case> cases = {{300, 300, {0, 0, 300, 300}, 84, 84},
                             {1024, 2, {0, 0, 1024, 2}, 1, 2},
                             {1, 2, {0, 0, 1, 2}, 1024, 1},
                             {1024, 1024, {0, 0, 1024, 1024}, 1, 1},
                             {300, 300, {3, 7, 5, 290}, 64, 32}};
  for (int c = 0; c < 40; ++c) {
    const int w = 1 + static_cast<int>(rng.below(300)), h = 1 + static_cast<int>(rng.below(300));
    const int x = static_cast<int>(rng.below(static_cast<std::uint32_t>(301 - w)));
    const int y = static_cast<int>(rng.below(static_cast<std::uint32_t>(301 - h)));
    const int d = c % 2 ? 32 : 64;
    cases.push_back({300, 300, {x, y, w, h}, d, d});
  }
  for (const Case& cs : cases) {
    std::vector<std::uint8_t> src(static_cast<std::size_t>(cs.sw) * cs.sh);
    for (auto& v : src) v = static_cast<std::uint8_t>(rng.below(256));
    if (cs.sw == 1024 && cs.sh == 1024)
      for (auto& v : src) v = 255;  // the largest possible sum
    std::vector<std::uint8_t> dst(static_cast<std::size_t>(cs.dw) * cs.dh);
    engine::resize_area(src.data(), cs.sw, cs.r, dst.data(), cs.dw, cs.dh);
    ASSERT_EQ(dst, reference_area(src, cs.sw, cs.r, cs.dw, cs.dh))
        << cs.r.x << "," << cs.r.y << " " << cs.r.w << "x" << cs.r.h << " -> " << cs.dw << "x"
        << cs.dh;
  }
}

TEST(Image, OversizeIsALoudError) {
  std::uint8_t px[4] = {};
  EXPECT_THROW(engine::resize_area(px, 2, {0, 0, 2, 2}, px, 2000, 1), arena::CapacityError);
}

}  // namespace
