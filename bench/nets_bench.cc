// Google Benchmark micro-benchmarks of the nets layers at the paper's shapes.
//
//   build/bench/loadkit_benchmarks --benchmark_filter=Nets
//
// The full-update figure is `loadkit bench nets` (cli/bench_nets_command.cc).
#include <benchmark/benchmark.h>

#include <vector>

#include "engine/fingerprint.h"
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

// Forward passes of the compact preset's first convolutions, one learner batch: the ego
// image (50 x 84x84x1 -> 20x20x16, 8x8 stride 4) and 200 object patches (32x32x1 -> 8x8x16,
// 4x4 stride 4).
void BM_NetsConvForward(benchmark::State& state, int n, int side, int k, int stride) {
  engine::pin_eigen_cache_sizes();
  nets::Params p;
  const int out = (side - k) / stride + 1;
  nets::Conv2d c = nets::make_conv(p, 1, 16, k, stride, 0, side, side, "c");
  nets::finalize(p);
  arena::Arena scratch(16 << 20, "scratch");
  std::vector<float> x(n * nets::in_size(c), 0.5f), y(n * nets::out_size(c));
  for (auto _ : state) {
    nets::forward(p, c, x.data(), n, y.data(), scratch, nets::Act::kLeaky);
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["GFLOPS"] = benchmark::Counter(
      2.0 * n * out * out * 16 * k * k * state.iterations() / 1e9, benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_NetsConvForward, compact_ego1, 50, 84, 8, 4)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_NetsConvForward, compact_obj1, 200, 32, 4, 4)->Unit(benchmark::kMicrosecond);

}  // namespace
