// agent/episode_view.h: the steps of a trace, a logged episode and a checkpoint's episode,
// with their images stored once and the network's outputs per step.
#include "agent/episode_view.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "agent/agents.h"
#include "agent/train.h"
#include "engine/hash.h"
#include "kitchen/trace.h"

namespace agent {
namespace {

int g_encoded = 0;
// A stand-in for PNG: the dimensions and a hash of the pixels.
std::string fake_encode(const std::uint8_t* px, int w, int h, int ch) {
  ++g_encoded;
  return std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(ch) + ":" +
         std::to_string(engine::hash_bytes(px, static_cast<std::size_t>(w) * h * ch));
}

kitchen::Trace random_trace(std::uint64_t seed, int steps) {
  return kitchen::record_random(kitchen::trace_header(kitchen::TaskId::CookPotato, {}, seed),
                                steps);
}

TEST(EpisodeView, TraceStepsFramesAndImagesStoredOnce) {
  const kitchen::Trace t = random_trace(4, 40);
  g_encoded = 0;
  ViewImages images(fake_encode);
  const ViewRun r = view_trace(images, t, {});
  ASSERT_EQ(r.steps.size(), 40u);
  EXPECT_EQ(r.total_steps, 40);
  EXPECT_EQ(g_encoded, images.count()) << "each distinct image is encoded once";
  std::set<std::string> hashes;
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    const ViewStep& s = r.steps[k];
    EXPECT_EQ(s.step, static_cast<int>(k) + 1);
    EXPECT_EQ(s.action, kitchen::action_type_name(t.steps[k].action.type));
    EXPECT_GE(s.frame, 0);
    EXPECT_GE(s.ego, 0);
    EXPECT_GE(s.frame_after, 0);
    EXPECT_FLOAT_EQ(s.reward, s.success ? 1.0f - 0.04f : -0.04f);
    if (k + 1 < r.steps.size() && !r.steps[k + 1].reset) {
      EXPECT_EQ(r.steps[k + 1].frame, s.frame_after) << "the next step acts on this frame";
    }
    for (const ViewObject& o : s.objects) {
      EXPECT_GE(o.patch, 0);
      EXPECT_FALSE(o.label.empty());
      EXPECT_LT(o.box.x0, o.box.x1);
    }
    EXPECT_EQ(s.failure.empty(), s.ok);
    EXPECT_EQ(s.target.empty(), kitchen::is_navigation(t.steps[k].action.type));
    hashes.insert(s.hash);
  }
  EXPECT_GT(hashes.size(), 1u);
  // a step that fails moves nothing: its frame is reused, not stored again
  EXPECT_LT(images.count(), static_cast<int>(r.steps.size()) * 3);
}

TEST(EpisodeView, RangeKeepsStepsFromTo) {
  const kitchen::Trace t = random_trace(4, 40);
  ViewImages all(fake_encode), part(fake_encode);
  const ViewRun a = view_trace(all, t, {});
  const ViewRun b = view_trace(part, t, {10, 14});
  ASSERT_EQ(b.steps.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(b.steps[k].step, 10 + k);
    EXPECT_EQ(b.steps[k].hash, a.steps[9 + k].hash);
    EXPECT_EQ(b.steps[k].changes.size(), a.steps[9 + k].changes.size());
  }
  EXPECT_EQ(b.total_steps, 40);
}

TEST(EpisodeView, TraceThatDoesNotReplayIsRefused) {
  kitchen::Trace t = random_trace(4, 20);
  t.steps[7].data_hash ^= 1;
  ViewImages images(fake_encode);
  try {
    view_trace(images, t, {});
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("step 8"), std::string::npos) << e.what();
  }
}

std::unique_ptr<CheckpointAgent> tiny_agent(const std::string& slug) {
  auto p = std::make_unique<CheckpointAgent>();
  p->cfg.task = "fill-cup";
  p->cfg.agent = slug;
  p->cfg.preset = "tiny";
  p->task = kitchen::TaskId::FillCup;
  AgentSpec spec;
  EXPECT_TRUE(parse_agent(slug, &spec));
  nets::ModelConfig net = net_config("tiny");
  net.patch = p->cfg.patch;
  p->learner = std::make_unique<Learner>(net, spec, learner_config_for(net), 9);
  return p;
}

TEST(EpisodeView, CheckpointEpisodeIsExplainsEpisodeWithNetworkOutputs) {
  auto p = tiny_agent("load");
  ViewImages images(fake_encode);
  const ViewRun r = view_checkpoint_episode(images, *p, 6, 60, 0.5f, {});
  const std::vector<ExplainedStep> e = explain_episode(*p, 6, 60, 0.5f);
  ASSERT_EQ(r.steps.size(), e.size());
  int random = 0, similarity = 0;
  for (std::size_t k = 0; k < e.size(); ++k) {
    const ViewStep& s = r.steps[k];
    EXPECT_EQ(s.action, kitchen::action_type_name(e[k].action.type));
    ASSERT_TRUE(s.net.present);
    EXPECT_EQ(s.net.random, e[k].greedy ? 0 : 1);
    EXPECT_FLOAT_EQ(s.net.q_action, e[k].q_action);
    EXPECT_FLOAT_EQ(s.net.epsilon, 0.5f);
    ASSERT_FALSE(s.net.top.empty());
    EXPECT_LE(s.net.top.size(), static_cast<std::size_t>(kTopQ) + 1);
    for (std::size_t i = 1; i < s.net.top.size(); ++i)
      EXPECT_GE(s.net.top[i - 1].q, s.net.top[i].q);
    bool nav = false;
    for (const ViewQ& q : s.net.top) {
      for (int a = 0; a < kitchen::kNumNavActions; ++a)
        nav |= q.action == kitchen::action_type_name(static_cast<std::uint8_t>(a));
    }
    EXPECT_TRUE(nav) << "the best navigation action is listed";
    EXPECT_TRUE(s.net.greedy || !e[k].greedy);
    EXPECT_TRUE(s.net.attention);
    double sum = 0;
    for (const ViewObject& o : s.objects) sum += o.attention;
    EXPECT_NEAR(sum, s.objects.empty() ? 0.0 : 1.0, 1e-4);
    random += s.net.random;
    if (s.net.similarity) {
      ++similarity;
      for (const ViewObject& o : s.objects) {
        EXPECT_GE(o.similarity, -1.001f);
        EXPECT_LE(o.similarity, 1.001f);
      }
    }
  }
  EXPECT_GT(random, 0);
  EXPECT_GT(similarity, 0) << "interactions of load show the object model's similarity";
}

TEST(EpisodeView, LoggedEpisodeWithCheckpointShowsTheNetworkOnEveryStep) {
  auto p = tiny_agent("aodqn");
  const kitchen::Trace t = record_checkpoint(*p, 3, 30, 0.2f);
  agent::LoggedEpisode e;
  e.index = 0;
  e.kind = agent::EpisodeKind::Evaluation;
  e.seed = 3;
  for (const kitchen::TraceStep& s : t.steps) e.actions.push_back(s.action);
  e.final_hash = t.steps.back().data_hash;
  ViewImages images(fake_encode);
  agent::EpisodeLogHeader h;
  h.kitchen = t.header;
  const ViewRun r = view_logged_episode(images, h, e, p.get(), {});
  ASSERT_EQ(r.steps.size(), 30u);
  for (const ViewStep& s : r.steps) {
    ASSERT_TRUE(s.net.present);
    EXPECT_EQ(s.net.random, -1) << "a log keeps no epsilon draws";
    EXPECT_FLOAT_EQ(s.net.epsilon, p->cfg.eval_epsilon);
    EXPECT_FALSE(s.net.similarity) << "aodqn has no object model";
  }
  e.final_hash ^= 1;
  EXPECT_THROW(view_logged_episode(images, h, e, nullptr, {}), std::runtime_error);
}

}  // namespace
}  // namespace agent
