// agent/evaluation: counting a checkpoint's evaluation episodes stage by stage (eval --stages)
// counts exactly those episodes and leaves them as they are.
#include "agent/evaluation.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "agent/explore_stats.h"
#include "agent/train.h"
#include "kitchen/action.h"
#include "tests/agent/tiny_config.h"

namespace {

TEST(Evaluation, StageCountsSeeTheSameEpisodesAndChangeNone) {
  const std::string dir = ::testing::TempDir() + "loadkit_evaluation_stages";
  std::system(("rm -rf '" + dir + "'").c_str());  // a run left by an earlier test run
  agent::train(agent_test::tiny_train_config("oracle", dir));
  const std::string ckpt = dir + "/checkpoint.bin";
  // epsilon 1: random episodes, so every stage of fill-cup's script gets tried
  const agent::EvalResult plain = agent::evaluate_checkpoint(ckpt, 3, 9, 1.0f);
  agent::ExploreStats s;
  const agent::EvalResult counted = agent::evaluate_checkpoint(ckpt, 3, 9, 1.0f, 1, &s);
  EXPECT_EQ(counted.episodes, plain.episodes);
  EXPECT_EQ(counted.successes, plain.successes);
  EXPECT_EQ(counted.frames, plain.frames);
  EXPECT_EQ(counted.mean_return, plain.mean_return);
  EXPECT_EQ(s.episodes, 3);
  EXPECT_EQ(s.successes, static_cast<long>(counted.successes));
  EXPECT_EQ(s.frames, static_cast<long>(counted.frames));
  long attempts = 0;
  for (const long a : s.attempts) attempts += a;
  EXPECT_EQ(attempts, s.frames);  // one action per frame, navigation included
  ASSERT_GT(s.num_stages, 0);
  long reachable = 0;
  for (int k = 0; k < s.num_stages; ++k) reachable += s.stages[k].frames_reachable;
  EXPECT_GT(reachable, 0);
  EXPECT_NE(agent::explore_stages_text(s).find(agent::explore_stage_name(s.stages[0])),
            std::string::npos);
}

}  // namespace
