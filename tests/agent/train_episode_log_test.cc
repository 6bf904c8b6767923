// agent/train.cc's episode-log hooks: every finished training and evaluation episode of a
// run is appended to OUT/episodes.bin (kitchen/trace.h) and replays exactly by index, as
// `loadkit replay OUT --episode K` does, also across `resume`.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "agent/episode_log.h"
#include "agent/train.h"
#include "kitchen/replay.h"
#include "kitchen/trace.h"
#include "tests/agent/tiny_config.h"

namespace {

TEST(TrainEpisodeLog, TrainingEpisodesReplayByIndex) {
  const std::string out = ::testing::TempDir() + "loadkit_episode_log_run";
  std::filesystem::remove_all(out);
  agent::TrainConfig c = agent_test::tiny_train_config("aodqn", out);
  c.seed = 5;
  c.steps = 1010;  // two 500-step episodes (unless one succeeds earlier) and a partial one
  c.eval_every = 100000;
  c.eval_frames = 10;
  c.learn_start = 990;
  c.update_every = 10;
  const agent::TrainResult r = agent::train(c);
  ASSERT_GE(r.episodes, 2u);
  const std::string log = out + "/episodes.bin";
  for (std::uint32_t k = 0; k < r.episodes; ++k) {
    agent::EpisodeLogHeader h;
    agent::LoggedEpisode e;
    std::string err;
    ASSERT_TRUE(agent::read_logged_episode(log, k, &h, &e, &err)) << err;
    EXPECT_EQ(e.kind, agent::EpisodeKind::Training);  // eval_every is past the budget...
    EXPECT_EQ(h.kitchen.task, kitchen::TaskId::FillCup);
    EXPECT_EQ(h.kitchen.cfg.visibility, kitchen::Visibility::RenderedBox);  // the default
    EXPECT_EQ(h.kitchen.cfg.layout, kitchen::kLatestLayout);
    EXPECT_STREQ(h.agent, "aodqn");
    EXPECT_GT(e.actions.size(), 0u);
    EXPECT_LE(e.actions.size(), 500u);
    const kitchen::EpisodeReplay rep = agent::replay_logged_episode(h, e, {});
    EXPECT_TRUE(rep.match) << "episode " << k;
    EXPECT_EQ(rep.steps, static_cast<int>(e.actions.size()));
  }
  agent::EpisodeLogHeader h;
  agent::LoggedEpisode e;
  std::string err;
  // ... except the final one (10 frames: no finished episode); the unfinished training
  // episode is not logged either
  EXPECT_FALSE(
      agent::read_logged_episode(log, static_cast<std::uint32_t>(r.episodes), &h, &e, &err));
}

std::vector<agent::LoggedEpisode> read_all(const std::string& log, agent::EpisodeLogHeader* h) {
  std::vector<agent::LoggedEpisode> all;
  agent::LoggedEpisode e;
  std::string err;
  while (agent::read_logged_episode(log, static_cast<std::uint32_t>(all.size()), h, &e, &err))
    all.push_back(e);
  return all;
}

// Train N steps, resume to 2N: evaluation episodes are logged (marked as evaluation, with
// their training step), indices continue after the resume without a repeat or a gap (the
// training episode open at the checkpoint is logged whole), and an episode of each kind
// from each half replays exactly.
TEST(TrainEpisodeLog, EvaluationEpisodesAndResumeToALongerBudget) {
  const std::string out = ::testing::TempDir() + "loadkit_episode_log_resume";
  std::filesystem::remove_all(out);
  constexpr std::uint64_t kHalf = 700;
  agent::TrainConfig c = agent_test::tiny_train_config("aodqn", out);
  c.seed = 6;
  c.steps = kHalf;
  c.eval_every = 350;
  c.eval_frames = 520;  // at least one finished 500-step evaluation episode
  c.learn_start = 600;
  c.update_every = 20;
  const agent::TrainResult first = agent::train(c);
  const agent::TrainResult second = agent::resume(out, {}, 2 * kHalf);
  EXPECT_EQ(second.steps, 2 * kHalf);

  agent::EpisodeLogHeader h;
  const std::vector<agent::LoggedEpisode> all = read_all(out + "/episodes.bin", &h);
  std::uint64_t training = 0, eval_rows = 0, spanning = 0;
  std::set<std::uint64_t> train_seeds;
  bool kind_half[2][2] = {};  // [kind][second half]
  for (const agent::LoggedEpisode& e : all) {
    const bool late = e.step > kHalf;
    kind_half[static_cast<int>(e.kind)][late] = true;
    if (e.kind == agent::EpisodeKind::Training) {
      ++training;
      EXPECT_TRUE(train_seeds.insert(e.seed).second) << "training episode logged twice";
      // begun before the resume, ended after it: logged whole
      if (late && e.step - e.actions.size() < kHalf) ++spanning;
    } else {
      EXPECT_EQ(e.step % c.eval_every, 0u);
      ++eval_rows;
    }
  }
  EXPECT_EQ(training, second.episodes) << "one record per training episode, no gap";
  EXPECT_GT(first.episodes, 0u);
  EXPECT_EQ(spanning, 1u);
  EXPECT_GE(eval_rows, 4u);  // evaluations at 350, 700, 1050, 1400
  for (int kind = 0; kind < 2; ++kind)
    for (int late = 0; late < 2; ++late)
      EXPECT_TRUE(kind_half[kind][late]) << "kind " << kind << " half " << late;
  for (const agent::LoggedEpisode& e : all) {
    const kitchen::EpisodeReplay rep = agent::replay_logged_episode(h, e, {});
    EXPECT_TRUE(rep.match) << "record " << e.index << " (" << agent::episode_kind_name(e.kind)
                           << ", step " << e.step << ")";
    EXPECT_EQ(rep.steps, static_cast<int>(e.actions.size()));
  }
  EXPECT_THROW(agent::resume(out, {}, kHalf), std::invalid_argument);  // below the steps taken
}

std::string file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// A run killed after a record was appended past its last checkpoint: resume drops that
// record, continues the open episode, and the log ends byte-identical to an uninterrupted
// run's (same binary, so the same header fingerprint).
TEST(TrainEpisodeLog, KilledRunLogEqualsTheWholeRun) {
  auto config = [](const std::string& out) {
    agent::TrainConfig c = agent_test::tiny_train_config("aodqn", out);
    c.seed = 8;
    c.steps = 1100;
    c.eval_every = 550;
    c.eval_frames = 520;
    c.learn_start = 1000;
    c.update_every = 20;
    return c;
  };
  const std::string whole = ::testing::TempDir() + "loadkit_episode_log_whole";
  const std::string killed = ::testing::TempDir() + "loadkit_episode_log_killed";
  std::filesystem::remove_all(whole);
  std::filesystem::remove_all(killed);
  agent::train(config(whole));
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    agent::TrainConfig c = config(killed);
    // checkpoint at 550; training episode 1 ends (and is appended) at 1000
    c.on_step = [](std::uint64_t step) {
      if (step == 1050) raise(SIGKILL);
    };
    agent::train(c);
    _exit(0);  // not reached
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  agent::EpisodeLogHeader h;
  // training 0 (ends at 500), evaluation at 550 (the checkpoint), training 1 (ends at 1000,
  // after the checkpoint: resume must drop it and play it again)
  const std::vector<agent::LoggedEpisode> before = read_all(killed + "/episodes.bin", &h);
  ASSERT_EQ(before.size(), 3u);
  EXPECT_EQ(before[2].kind, agent::EpisodeKind::Training);
  EXPECT_EQ(before[2].step, 1000u);
  agent::resume(killed);
  const std::vector<agent::LoggedEpisode> all = read_all(whole + "/episodes.bin", &h);
  EXPECT_EQ(all.size(), 4u);  // + the evaluation at 1100
  const std::string a = file_bytes(whole + "/episodes.bin"),
                    b = file_bytes(killed + "/episodes.bin");
  EXPECT_TRUE(a == b) << a.size() << " vs " << b.size() << " bytes";
}

}  // namespace
