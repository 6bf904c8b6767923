// Google Benchmark micro-benchmarks of the nets layers at the paper's shapes.
//
//   build/bench/loadkit_benchmarks --benchmark_filter=Nets
//
// The full-update figure is `loadkit bench nets` (cli/bench_nets_command.cc).
#include <benchmark/benchmark.h>

#include <vector>

#include "engine/fingerprint.h"
#include "nets/direct_conv.h"
#include "nets/layers.h"

namespace {

// Object encoder conv 2 of the paper preset: 1000 patches, 16x16x32 -> 8x8x64.
void BM_NetsConvObj2(benchmark::State& state) {
  engine::pin_eigen_cache_sizes();
  nets::Params p;
  nets::Conv2d c = nets::make_conv(p, 32, 64, 4, 2, 1, 16, 16, "c");
  nets::finalize(p);
  arena::Arena scratch(16 << 20, "scratch");
  const int n = static_cast<int>(state.range(0));
  std::vector<float> x(n * nets::in_size(c), 0.5f), y(n * nets::out_size(c)), dx(x.size());
  for (auto _ : state) {
    nets::forward(p, c, x.data(), n, y.data(), scratch);
    nets::backward(p, c, x.data(), y.data(), n, dx.data(), scratch);
    benchmark::DoNotOptimize(dx.data());
  }
  const double flop = 3.0 * 2.0 * n * 64 * 64 * 512;
  state.counters["GFLOPS"] =
      benchmark::Counter(flop * state.iterations() / 1e9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_NetsConvObj2)->Arg(1000)->Unit(benchmark::kMillisecond);

// Q_int first layer of the paper preset: 1000 rows, 1792 -> 256.
void BM_NetsLinearQint(benchmark::State& state) {
  engine::pin_eigen_cache_sizes();
  nets::Params p;
  nets::Linear l = nets::make_linear(p, 1792, 256, "fc");
  nets::finalize(p);
  const int rows = static_cast<int>(state.range(0));
  std::vector<float> x(rows * 1792, 0.5f), y(rows * 256), dx(x.size());
  for (auto _ : state) {
    nets::forward(p, l, x.data(), rows, y.data());
    nets::backward(p, l, x.data(), y.data(), rows, dx.data(), false);
    benchmark::DoNotOptimize(dx.data());
  }
  state.counters["GFLOPS"] = benchmark::Counter(
      3.0 * 2.0 * rows * 1792 * 256 * state.iterations() / 1e9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_NetsLinearQint)->Arg(1000)->Unit(benchmark::kMillisecond);

// Forward passes of the compact preset's convolutions on one learner batch, computed from
// the images (nets/direct_conv.h) and, for the ratio, through im2col columns: the ego image
// (50 x 84x84x1 -> 20x20x16, 8x8 stride 4 -> 9x9x32, 4x4 stride 2) and 200 object patches
// (32x32x1 -> 8x8x16, 4x4 stride 4 -> 4x4x32, 4x4 stride 2 padding 1).
struct ConvShape {
  int n, cin, cout, side, k, stride, pad;
};
nets::Conv2d bench_conv(nets::Params& p, const ConvShape& s) {
  engine::pin_eigen_cache_sizes();
  const nets::Conv2d c =
      nets::make_conv(p, s.cin, s.cout, s.k, s.stride, s.pad, s.side, s.side, "c");
  nets::finalize(p);
  return c;
}
void BM_NetsConvForward(benchmark::State& state, ConvShape s, bool direct) {
  nets::Params p;
  const nets::Conv2d c = bench_conv(p, s);
  arena::Arena scratch(16 << 20, "scratch");
  std::vector<float> x(s.n * nets::in_size(c), 0.5f), y(s.n * nets::out_size(c));
  nets::set_direct_conv_enabled(direct);
  for (auto _ : state) {
    nets::forward(p, c, x.data(), s.n, y.data(), scratch, nets::Act::kLeaky);
    benchmark::DoNotOptimize(y.data());
  }
  nets::set_direct_conv_enabled(true);
  state.counters["GFLOPS"] =
      benchmark::Counter(2.0 * s.n * c.hout * c.wout * s.cout * s.k * s.k * s.cin *
                             static_cast<double>(state.iterations()) / 1e9,
                         benchmark::Counter::kIsRate);
}
constexpr ConvShape kEgo1{50, 1, 16, 84, 8, 4, 0}, kEgo2{50, 16, 32, 20, 4, 2, 0};
constexpr ConvShape kObj1{200, 1, 16, 32, 4, 4, 0}, kObj2{200, 16, 32, 8, 4, 2, 1};
// The backward pass of the same layers (weight, bias and, but for the first layers, input
// gradients), the weight gradient read from the images and, for the ratio, from columns.
void BM_NetsConvBackward(benchmark::State& state, ConvShape s, bool direct) {
  nets::Params p;
  const nets::Conv2d c = bench_conv(p, s);
  arena::Arena scratch(24 << 20, "scratch");
  std::vector<float> x(s.n * nets::in_size(c), 0.5f), dy(s.n * nets::out_size(c), 0.25f);
  std::vector<float> dx(s.cin > 1 ? x.size() : 0);
  nets::set_direct_conv_enabled(direct);
  for (auto _ : state) {
    nets::backward(p, c, x.data(), dy.data(), s.n, dx.empty() ? nullptr : dx.data(), scratch);
    benchmark::DoNotOptimize(nets::grad(p, c.w));
  }
  nets::set_direct_conv_enabled(true);
}
// the paper preset's first layers: 32 channels from 64 and 16 taps (32 px patches)
constexpr ConvShape kPaperEgo1{50, 1, 32, 84, 8, 4, 0}, kPaperObj1{200, 1, 32, 32, 4, 2, 1};
BENCHMARK_CAPTURE(BM_NetsConvForward, paper_ego1, kPaperEgo1, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvForward, paper_ego1_im2col, kPaperEgo1, false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvForward, paper_obj1, kPaperObj1, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvForward, paper_obj1_im2col, kPaperObj1, false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvForward, ego1, kEgo1, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvForward, ego1_im2col, kEgo1, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvForward, ego2, kEgo2, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvForward, ego2_im2col, kEgo2, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvForward, obj1, kObj1, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvForward, obj1_im2col, kObj1, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvForward, obj2, kObj2, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvForward, obj2_im2col, kObj2, false)->Unit(benchmark::kMicrosecond);

BENCHMARK_CAPTURE(BM_NetsConvBackward, ego1, kEgo1, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvBackward, ego1_im2col, kEgo1, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvBackward, ego2, kEgo2, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvBackward, ego2_im2col, kEgo2, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvBackward, obj2, kObj2, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvBackward, obj2_im2col, kObj2, false)->Unit(benchmark::kMicrosecond);

}  // namespace
