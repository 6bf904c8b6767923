// Kitchen micro-benchmarks: step() under a random policy per task, reset, and one scripted
// solve. The CLI's `loadkit bench env --json` is the headline figure; these break it down.
#include <benchmark/benchmark.h>

#include "engine/collision.h"
#include "kitchen/scenarios.h"
#include "kitchen/solver.h"
#include "kitchen/step.h"

namespace {

void BM_KitchenRandomStep(benchmark::State& state) {
  engine::warm_up_collision();
  const auto task = static_cast<kitchen::TaskId>(state.range(0));
  const kitchen::Model m = kitchen::build_model(task, {});
  static kitchen::Data d;
  kitchen::RandomPolicy pol = kitchen::RandomPolicy::from_seed(1);
  kitchen::reset(m, d, pol.next_episode_seed());
  for (auto _ : state) benchmark::DoNotOptimize(kitchen::random_step(m, d, pol));
  state.SetLabel(kitchen::task_slug(task));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_KitchenRandomStep)->DenseRange(0, kitchen::kNumTasks - 1);

void BM_KitchenReset(benchmark::State& state) {
  const kitchen::Model m = kitchen::build_model(kitchen::TaskId::MakeSalad, {});
  static kitchen::Data d;
  std::uint64_t seed = 0;
  for (auto _ : state) {
    kitchen::reset(m, d, ++seed);
    benchmark::DoNotOptimize(d.visible.size());
  }
}
BENCHMARK(BM_KitchenReset);

void BM_KitchenSolveEpisode(benchmark::State& state) {
  const kitchen::Model m = kitchen::build_model(kitchen::TaskId::ApplePlateTable, {});
  static kitchen::Data d;
  int spawn = 0;
  for (auto _ : state) {
    kitchen::reset_at_spawn(m, d, 1, spawn);
    spawn = (spawn + 1) % kitchen::kNumSpawns;
    benchmark::DoNotOptimize(kitchen::solve(m, d).steps);
  }
}
BENCHMARK(BM_KitchenSolveEpisode);

}  // namespace
