// agent/policy.h: a trained checkpoint's agent records traces that replay exactly, act
// greedily at epsilon 0, and depend only on (checkpoint, seed, steps, epsilon).
#include "agent/policy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>

#include "agent/env.h"
#include "agent/serialize.h"
#include "kitchen/replay.h"
#include "kitchen/trace_file.h"
#include "tests/agent/tiny_config.h"

namespace {

// A tiny run (tests/agent/train_test.cc's budget): enough for a real checkpoint.
std::string train_tiny_checkpoint(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "loadkit_policy_" + name;
  std::system(("rm -rf '" + dir + "'").c_str());
  agent::train(agent_test::tiny_train_config("load", dir));
  return dir + "/checkpoint.bin";
}

TEST(CheckpointPolicy, TraceReplaysAndDependsOnlyOnTheSeed) {
  const std::string ckpt = train_tiny_checkpoint("replay");
  auto p = agent::load_checkpoint_agent(ckpt);
  EXPECT_EQ(p->cfg.agent, "load");
  EXPECT_EQ(p->task, kitchen::TaskId::FillCup);
  const kitchen::Trace t = agent::record_checkpoint(*p, 7, 600, 0.1f);
  ASSERT_EQ(t.steps.size(), 600u);
  EXPECT_EQ(t.header.policy, kitchen::TracePolicy::Checkpoint);
  EXPECT_STREQ(t.header.producer, "load tiny");
  EXPECT_EQ(t.header.seed, 7u);
  EXPECT_EQ(t.header.cfg.visibility, kitchen::Visibility::RenderedBox);  // the run's
  EXPECT_EQ(t.header.cfg.layout, kitchen::kLatestLayout);
  EXPECT_EQ(t.header.patch_size, 32);
  int resets = 0;
  for (const kitchen::TraceStep& s : t.steps) resets += (s.flags & kitchen::kStepReset) != 0;
  EXPECT_GE(resets, 1);  // 600 steps > the 500-step episode limit

  const std::string path = ::testing::TempDir() + "loadkit_policy.trace";
  kitchen::save_trace(t, path);
  kitchen::Trace u;
  std::string err;
  ASSERT_TRUE(kitchen::load_trace(path, &u, &err)) << err;
  const kitchen::ReplayResult r = kitchen::replay_trace(u, {});
  EXPECT_FALSE(r.diverged) << r.report;
  EXPECT_EQ(r.steps, 600);

  // a fresh load with the same seed gives the same trace; another seed another one
  auto q = agent::load_checkpoint_agent(ckpt);
  const kitchen::Trace again = agent::record_checkpoint(*q, 7, 600, 0.1f);
  ASSERT_EQ(again.steps.size(), t.steps.size());
  for (std::size_t k = 0; k < t.steps.size(); ++k)
    ASSERT_EQ(again.steps[k].data_hash, t.steps[k].data_hash) << "step " << k + 1;
  const kitchen::Trace other = agent::record_checkpoint(*q, 8, 600, 0.1f);
  EXPECT_NE(other.steps.back().data_hash, t.steps.back().data_hash);
}

struct GreedyCheck {
  agent::Learner* learner;
  const kitchen::Trace* trace;
  int checked = 0, mismatches = 0;
};

// At epsilon 0 every recorded action is the network's greedy action on the observation the
// replay rebuilds before that step.
TEST(CheckpointPolicy, EpsilonZeroActsGreedily) {
  const std::string ckpt = train_tiny_checkpoint("greedy");
  auto p = agent::load_checkpoint_agent(ckpt);
  const kitchen::Trace t = agent::record_checkpoint(*p, 11, 200, 0.0f);
  GreedyCheck g{p->learner.get(), &t};
  kitchen::ReplayOptions opt;
  opt.ctx = &g;
  opt.after_step = [](void* ctx, int step, kitchen::TraceSim& sim) {
    auto* c = static_cast<GreedyCheck*>(ctx);
    if (step >= static_cast<int>(c->trace->steps.size())) return;
    const kitchen::TraceStep& next = c->trace->steps[step];
    if (next.flags & kitchen::kStepReset) return;  // chosen on the reset's observation
    const int a = agent::greedy_action(*c->learner, agent::observation_frame(sim.obs));
    ++c->checked;
    c->mismatches += a != agent::encode_action(next.action);
  };
  EXPECT_FALSE(kitchen::replay_trace(t, opt).diverged);
  EXPECT_GE(g.checked, 150);
  EXPECT_EQ(g.mismatches, 0);
}

TEST(CheckpointPolicy, BadCheckpointIsRefusedInOneLine) {
  EXPECT_THROW(agent::load_checkpoint_agent(::testing::TempDir() + "no_such_checkpoint.bin"),
               agent::FormatError);
}

}  // namespace

namespace agent {
namespace {

// explain_episode plays the same greedy policy as record_checkpoint (same actions from the
// same seed at epsilon 0), reports the Q value it maximised, and is a function of its seed.
TEST(ExplainEpisode, IsTheGreedyPolicyWithItsValues) {
  const std::string ckpt = train_tiny_checkpoint("explain");
  auto p = load_checkpoint_agent(ckpt);
  const std::vector<ExplainedStep> e = explain_episode(*p, 11, 200, 0.0f);
  ASSERT_EQ(e.size(), 200u);  // fill-cup is not completed by a 120-step agent in 200 steps
  const kitchen::Trace t = record_checkpoint(*p, 11, 200, 0.0f);
  for (std::size_t k = 0; k < e.size(); ++k) {
    ASSERT_EQ(e[k].action.type, t.steps[k].action.type) << "step " << k;
    ASSERT_EQ(e[k].action.target, t.steps[k].action.target) << "step " << k;
    EXPECT_TRUE(e[k].greedy);
    const float best = std::max(
        e[k].q_best_nav, e[k].best_interaction < 0 ? e[k].q_best_nav : e[k].q_best_interaction);
    EXPECT_EQ(e[k].q_action, best) << "step " << k;
    EXPECT_FLOAT_EQ(e[k].reward, -0.04f);
    if (e[k].action.type >= kitchen::kNumNavActions) {
      ASSERT_LT(e[k].action.target, e[k].visible);
      EXPECT_GE(e[k].target_id, 0);
    } else {
      EXPECT_EQ(e[k].target_id, -1);
    }
  }
  const std::vector<ExplainedStep> again = explain_episode(*p, 11, 200, 0.0f);
  ASSERT_EQ(again.size(), e.size());
  for (std::size_t k = 0; k < e.size(); ++k) {
    EXPECT_EQ(again[k].q_action, e[k].q_action);
    EXPECT_EQ(again[k].ok, e[k].ok);
  }
  // epsilon 1: every action is a draw, valid for its frame
  const std::vector<ExplainedStep> r = explain_episode(*p, 11, 100, 1.0f);
  for (const ExplainedStep& s : r) {
    EXPECT_FALSE(s.greedy);
    if (s.action.type >= kitchen::kNumNavActions) {
      EXPECT_LT(s.action.target, s.visible);
    }
  }
  EXPECT_THROW(explain_episode(*p, 11, 0, 0.0f), std::invalid_argument);
  EXPECT_THROW(explain_episode(*p, 11, 10, 1.5f), std::invalid_argument);
}

}  // namespace
}  // namespace agent
