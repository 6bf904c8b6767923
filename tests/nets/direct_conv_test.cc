// nets/direct_conv.h: the presets' layers computed from their images give the im2col path's
// bits, at any thread count; other layers keep the im2col path.
#include "nets/direct_conv.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "arena/arena.h"
#include "engine/fingerprint.h"
#include "nets/gemm.h"
#include "nets/models.h"
#include "nets/thread_pool.h"
#include "tests/nets/grad_check.h"

namespace {

struct Shape {
  int cout, cin, side, k, stride, pad;
};

// Values of both signs, with exact zeros of both signs among them (their products and sums
// are where a changed order or a skipped tap would flip a zero's sign).
void fill_with_zeros(std::vector<float>& v, engine::Rng& rng) {
  nets_test::fill_uniform(v.data(), v.size(), rng, -2.0f, 2.0f);
  for (float& f : v) {
    const std::uint32_t r = rng.below(16);
    if (r == 0) f = 0.0f;
    if (r == 1) f = -0.0f;
  }
}

nets::Conv2d conv_of(nets::Params& p, const Shape& sh) {
  const nets::Conv2d c =
      nets::make_conv(p, sh.cin, sh.cout, sh.k, sh.stride, sh.pad, sh.side, sh.side, "c");
  nets::finalize(p);
  return c;
}

std::vector<float> conv_forward(nets::Params& p, const nets::Conv2d& c, const std::vector<float>& x,
                                int n, nets::Act act, nets::ThreadPool* pool, bool direct) {
  arena::Arena scratch(std::size_t{32} << 20, "direct conv test");
  std::vector<float> y(static_cast<std::size_t>(n) * nets::out_size(c), 7.0f);
  nets::set_direct_conv_enabled(direct);
  nets::forward(p, c, x.data(), n, y.data(), scratch, act, pool);
  nets::set_direct_conv_enabled(true);
  return y;
}

TEST(DirectConv, GivesTheIm2colPathsBitsAtAnyThreadCount) {
  engine::pin_eigen_cache_sizes();
  const double saved_min_macs = nets::min_task_macs();
  nets::set_min_task_macs(0);  // split every product that can be split
  nets::ThreadPool pool2(2), pool3(3);
  nets::ThreadPool* pools[] = {nullptr, &pool2, &pool3};
  // 16 channels: the compact preset's first ego and patch layers (32 and 64 px patches),
  // and other tap counts; 32 channels: its second layers (the patch one padded), the paper
  // preset's first ones, and tap counts on both sides of the one-packet kernel's peeling by
  // 8 (1, 27, 45 taps), padded images read from their padded copies and, for one of a
  // single position and one too large to copy, from columns
  const Shape shapes[] = {{16, 1, 84, 8, 4, 0},  {16, 1, 32, 4, 4, 0},  {16, 1, 64, 4, 4, 0},
                          {16, 4, 12, 3, 1, 0},  {16, 1, 9, 8, 1, 0},   {16, 2, 7, 1, 2, 0},
                          {16, 3, 10, 2, 3, 0},  {32, 16, 20, 4, 2, 0}, {32, 16, 8, 4, 2, 1},
                          {32, 16, 16, 4, 2, 1}, {32, 1, 84, 8, 4, 0},  {32, 1, 32, 4, 2, 1},
                          {32, 1, 6, 1, 1, 0},   {32, 3, 9, 3, 1, 1},   {32, 5, 11, 3, 2, 2},
                          {32, 4, 3, 3, 3, 1},   {32, 3, 60, 3, 2, 1}};
  engine::Rng rng = engine::Rng::from_seed(41);
  int compared = 0;
  for (const Shape& sh : shapes) {
    nets::Params p;
    const nets::Conv2d c = conv_of(p, sh);
    // the comparison below would pass by itself if every call fell back to the columns
    ASSERT_TRUE(nets::direct_conv_applies(c)) << "side " << sh.side << " k " << sh.k;
    ASSERT_TRUE(nets::direct_conv_call_fits(c, 2)) << "side " << sh.side << " k " << sh.k;
    ASSERT_TRUE(nets::direct_conv_call_fits(c, nets::kGemmChunk)) << "side " << sh.side;
    std::vector<float> w(static_cast<std::size_t>(c.cout) * c.k * c.k * c.cin), b(c.cout);
    fill_with_zeros(w, rng);
    fill_with_zeros(b, rng);
    std::memcpy(nets::value(p, c.w), w.data(), sizeof(float) * w.size());
    std::memcpy(nets::value(p, c.b), b.data(), sizeof(float) * b.size());
    // image counts whose rows end a 512-row call on every remainder of 4
    for (const int n : {1, 2, 3, 9, 13}) {
      std::vector<float> x(static_cast<std::size_t>(n) * nets::in_size(c));
      fill_with_zeros(x, rng);
      for (const nets::Act act : {nets::Act::kNone, nets::Act::kLeaky}) {
        const std::vector<float> ref = conv_forward(p, c, x, n, act, nullptr, false);
        for (nets::ThreadPool* pool : pools) {
          const std::vector<float> y = conv_forward(p, c, x, n, act, pool, true);
          ASSERT_EQ(std::memcmp(y.data(), ref.data(), sizeof(float) * y.size()), 0)
              << "cout " << sh.cout << " cin " << sh.cin << " side " << sh.side << " k " << sh.k
              << " stride " << sh.stride << " images " << n << " threads "
              << nets::pool_threads(pool);
          ++compared;
        }
      }
    }
  }
  nets::set_min_task_macs(saved_min_macs);
  EXPECT_EQ(compared, 17 * 5 * 2 * 3);
}

// The weight and input gradients without columns (read from the images or their padded
// copies; added into dx position by position) give the columns' bits, onto gradients that
// hold values already, over several chunks of images and several of Eigen's kc blocks, at
// 1 to 3 threads; the bias gradient is the columns path's too.
TEST(DirectConv, BackwardGivesTheColumnsBitsAtAnyThreadCount) {
  engine::pin_eigen_cache_sizes();
  const double saved_min_macs = nets::min_task_macs();
  nets::set_min_task_macs(0);
  nets::ThreadPool pool2(2), pool3(3);
  nets::ThreadPool* pools[] = {nullptr, &pool2, &pool3};
  // the compact preset's ego layers and padded patch layer (32 and 64 px), the paper
  // preset's ego layer, and 72 taps (three whole panels of 24), unpadded and padded
  const Shape shapes[] = {{16, 1, 84, 8, 4, 0},  {32, 16, 20, 4, 2, 0}, {32, 16, 8, 4, 2, 1},
                          {32, 16, 16, 4, 2, 1}, {32, 1, 84, 8, 4, 0},  {16, 8, 9, 3, 1, 0},
                          {32, 8, 10, 3, 2, 1}};
  engine::Rng rng = engine::Rng::from_seed(43);
  int compared = 0;
  for (const Shape& sh : shapes) {
    nets::Params p;
    const nets::Conv2d c = conv_of(p, sh);
    ASSERT_TRUE(nets::direct_weight_grad_applies(c)) << "side " << sh.side << " k " << sh.k;
    const std::size_t nw = static_cast<std::size_t>(c.cout) * c.k * c.k * c.cin;
    std::vector<float> w(nw), g0(nw), gb0(c.cout);
    fill_with_zeros(w, rng);
    fill_with_zeros(g0, rng);
    fill_with_zeros(gb0, rng);
    std::memcpy(nets::value(p, c.w), w.data(), sizeof(float) * nw);
    // 1 and 3 images, and the images of two chunks of columns and one more
    const std::size_t column_floats = static_cast<std::size_t>(c.hout) * c.wout * nw / c.cout;
    const int chunk = static_cast<int>(nets::kConvColumnFloats / column_floats);
    for (const int n : {1, 3, 2 * chunk + 1}) {
      std::vector<float> x(static_cast<std::size_t>(n) * nets::in_size(c));
      std::vector<float> dy(static_cast<std::size_t>(n) * nets::out_size(c));
      fill_with_zeros(x, rng);
      fill_with_zeros(dy, rng);
      std::vector<float> ref_gw, ref_gb, ref_dx;
      for (int path = 0; path < 4; ++path) {
        const bool direct = path > 0;
        nets::ThreadPool* pool = pools[path > 0 ? path - 1 : 0];
        std::memcpy(nets::grad(p, c.w), g0.data(), sizeof(float) * nw);
        std::memcpy(nets::grad(p, c.b), gb0.data(), sizeof(float) * c.cout);
        std::vector<float> dx(x.size(), 7.0f);
        arena::Arena scratch(std::size_t{64} << 20, "direct conv backward test");
        nets::set_direct_conv_enabled(direct);
        nets::backward(p, c, x.data(), dy.data(), n, dx.data(), scratch, pool);
        nets::set_direct_conv_enabled(true);
        std::vector<float> gw(nets::grad(p, c.w), nets::grad(p, c.w) + nw);
        std::vector<float> gb(nets::grad(p, c.b), nets::grad(p, c.b) + c.cout);
        if (!direct) {
          ref_gw = gw, ref_gb = gb, ref_dx = dx;
          continue;
        }
        const std::string where = "cout " + std::to_string(sh.cout) + " side " +
                                  std::to_string(sh.side) + " images " + std::to_string(n) +
                                  " threads " + std::to_string(nets::pool_threads(pool));
        ASSERT_EQ(std::memcmp(gw.data(), ref_gw.data(), sizeof(float) * nw), 0) << where;
        ASSERT_EQ(std::memcmp(gb.data(), ref_gb.data(), sizeof(float) * c.cout), 0) << where;
        ASSERT_EQ(std::memcmp(dx.data(), ref_dx.data(), sizeof(float) * dx.size()), 0) << where;
        ++compared;
      }
    }
  }
  nets::set_min_task_macs(saved_min_macs);
  EXPECT_EQ(compared, 7 * 3 * 3);
}

TEST(DirectConv, AppliesToThePresetsLayersOf16And32Channels) {
  engine::pin_eigen_cache_sizes();
  nets::Params p;
  nets::Model compact(nets::compact_config(), 1), paper(nets::paper_config(), 1);
  for (const nets::Model* m : {&compact, &paper}) {
    EXPECT_TRUE(nets::direct_conv_applies(m->ego_conv[0]));
    EXPECT_TRUE(nets::direct_conv_applies(m->obj_conv[0]));
  }
  EXPECT_TRUE(nets::direct_conv_applies(compact.ego_conv[1]));
  EXPECT_TRUE(nets::direct_conv_applies(compact.obj_conv[1]));
  EXPECT_FALSE(nets::direct_conv_applies(paper.ego_conv[1]));  // 64 channels
  EXPECT_FALSE(nets::direct_conv_applies(paper.obj_conv[1]));
  const nets::Conv2d wide = nets::make_conv(p, 2, 16, 8, 4, 0, 84, 84, "wide");  // 128 taps
  EXPECT_FALSE(nets::direct_conv_applies(wide));
  const nets::Conv2d padded = nets::make_conv(p, 1, 16, 4, 2, 1, 32, 32, "padded");
  EXPECT_FALSE(nets::direct_conv_applies(padded));  // the 16-channel path reads in place
  // one row is a matrix-vector product in Eigen; 512 taps are more than one kc block
  EXPECT_FALSE(nets::direct_conv_call_fits(compact.obj_conv[1], 1));
  const nets::Conv2d deep = nets::make_conv(p, 32, 32, 4, 1, 0, 8, 8, "deep");  // 512 taps
  EXPECT_TRUE(nets::direct_conv_applies(deep));
  EXPECT_FALSE(nets::direct_conv_call_fits(deep, 64));
  nets::set_direct_conv_enabled(false);
  EXPECT_FALSE(nets::direct_conv_applies(compact.ego_conv[0]));
  nets::set_direct_conv_enabled(true);
}

}  // namespace
