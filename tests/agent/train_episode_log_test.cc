// agent/train.cc's episode-log hook: every finished training episode of a run is appended
// to OUT/episodes.bin (kitchen/trace.h) and replays exactly by index, as
// `loadkit replay OUT --episode K` does.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "agent/train.h"
#include "kitchen/replay.h"
#include "kitchen/trace.h"

namespace {

TEST(TrainEpisodeLog, TrainingEpisodesReplayByIndex) {
  const std::string out = ::testing::TempDir() + "loadkit_episode_log_run";
  std::filesystem::remove_all(out);
  agent::TrainConfig c;
  c.task = "fill-cup";
  c.agent = "aodqn";
  c.preset = "tiny";
  c.seed = 5;
  c.steps = 1010;  // two 500-step episodes (unless one succeeds earlier) and a partial one
  c.eval_every = 100000;
  c.eval_frames = 10;
  c.learn_start = 990;
  c.update_every = 10;
  c.replay_frames = 1024;
  c.sil_frames = 1024;
  c.out = out;
  c.progress = false;
  const agent::TrainResult r = agent::train(c);
  ASSERT_GE(r.episodes, 2u);
  const std::string log = out + "/episodes.bin";
  for (std::uint32_t k = 0; k < r.episodes; ++k) {
    kitchen::TraceHeader h;
    kitchen::LoggedEpisode e;
    std::string err;
    ASSERT_TRUE(kitchen::read_logged_episode(log, k, &h, &e, &err)) << err;
    EXPECT_EQ(h.task, kitchen::TaskId::FillCup);
    EXPECT_EQ(h.cfg.visibility, kitchen::Visibility::Rendered);
    EXPECT_STREQ(h.agent, "aodqn");
    EXPECT_GT(e.actions.size(), 0u);
    EXPECT_LE(e.actions.size(), 500u);
    const kitchen::EpisodeReplay rep = kitchen::replay_logged_episode(h, e, {});
    EXPECT_TRUE(rep.match) << "episode " << k;
    EXPECT_EQ(rep.steps, static_cast<int>(e.actions.size()));
  }
  kitchen::TraceHeader h;
  kitchen::LoggedEpisode e;
  std::string err;
  EXPECT_FALSE(kitchen::read_logged_episode(log, static_cast<std::uint32_t>(r.episodes), &h, &e,
                                            &err));  // the unfinished episode is not logged
}

}  // namespace
