// How many learner threads a sweep's cell gets (agent/sweep_process.h cell_threads).
#include "agent/sweep_process.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "nets/thread_pool.h"

namespace {

agent::SweepCell cell_with(std::vector<std::string> extra) {
  agent::SweepCell c;
  c.train_args = {"--task", "fill-cup", "--agent", "oracle", "--seed", "1"};
  c.train_args.insert(c.train_args.end(), extra.begin(), extra.end());
  c.train_args.insert(c.train_args.end(), {"--out", "fill-cup-oracle-1"});
  return c;
}

TEST(SweepProcess, CellThreadsAreTheFlagThenThePlanThenSlurmThenTheCoresShared) {
  const agent::SweepCell plain = cell_with({});
  const int cpus = nets::usable_cpus();
  // the usable cores shared among the cells at once, at least 1 each
  EXPECT_EQ(agent::cell_threads(plain, 0, 1), std::min(cpus, nets::kMaxThreads));
  EXPECT_EQ(agent::cell_threads(plain, 0, cpus), 1);
  EXPECT_EQ(agent::cell_threads(plain, 0, cpus * 4), 1);
  if (cpus >= 2) {
    EXPECT_EQ(agent::cell_threads(plain, 0, 2), cpus / 2);
  }
  // a Slurm allocation comes before the share, the plan's --threads before both
  EXPECT_EQ(agent::cell_threads(plain, 0, 1, 3), 3);
  EXPECT_EQ(agent::cell_threads(plain, 0, 1, 1000), nets::kMaxThreads);
  const agent::SweepCell planned = cell_with({"--protocol", "results", "--threads", "5"});
  EXPECT_EQ(agent::cell_threads(planned, 0, cpus), 5);
  EXPECT_EQ(agent::cell_threads(planned, 0, 1, 3), 5);
  EXPECT_EQ(agent::cell_threads(cell_with({"--threads=6"}), 0, 1, 3), 6);
  // not a count: 0, which train refuses in one line
  EXPECT_EQ(agent::cell_threads(cell_with({"--threads", "two"}), 0, 1), 0);
  EXPECT_EQ(agent::cell_threads(cell_with({"--threads", "99999999999999999999"}), 0, 1), 0);
  EXPECT_EQ(agent::cell_threads(cell_with({"--threads", "3x"}), 0, 1), 0);
  EXPECT_EQ(agent::cell_threads(cell_with({"--threads=-2"}), 0, 1), 0);
  // sweep run --threads / sweep cell --threads comes first
  EXPECT_EQ(agent::cell_threads(planned, 2, cpus, 3), 2);
}

}  // namespace
