#include "nets/benchmark.h"

#include <gtest/gtest.h>

#include <string>

namespace {

TEST(Benchmark, ReportsRequiredFieldsAndZeroAllocations) {
  nets::BenchOptions o;
  o.preset = "compact";
  o.batch = 4;
  o.updates = 1;
  o.measure_sgemm = false;
  const nets::BenchResult r = nets::run_update_bench(o);
  EXPECT_EQ(r.allocs_per_update, 0.0);
  EXPECT_GT(r.ms_per_update, 0.0);
  EXPECT_GT(r.gflops, 0.0);
  EXPECT_LE(r.scratch_high_water, r.scratch_capacity);
  const std::string j = nets::to_json(r);
  for (const char* key :
       {"\"ms_per_update\"", "\"gflops\"", "\"allocs_per_update\"", "\"conv_fraction_of_sgemm\""})
    EXPECT_NE(j.find(key), std::string::npos) << key;
  o.preset = "nope";
  EXPECT_THROW(nets::run_update_bench(o), std::invalid_argument);
}

TEST(Benchmark, CompactPresetNeedsAboutTenTimesFewerFlops) {
  nets::ModelConfig p = nets::paper_config(), c = nets::compact_config();
  p.max_batch = c.max_batch = 1;
  nets::Model mp(p, 1), mc(c, 1);
  const double ratio = nets::count_flops(mp, 50).update / nets::count_flops(mc, 50).update;
  EXPECT_GT(ratio, 8.0);
  EXPECT_LT(ratio, 20.0);
}

}  // namespace
