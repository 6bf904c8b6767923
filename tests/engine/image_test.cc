#include "engine/image.h"

#include <gtest/gtest.h>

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

TEST(Image, OversizeIsALoudError) {
  std::uint8_t px[4] = {};
  EXPECT_THROW(engine::resize_area(px, 2, {0, 0, 2, 2}, px, 2000, 1), arena::CapacityError);
}

}  // namespace
