#include "agent/episode_log.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "agent/serialize.h"
#include "arena/alloc_counter.h"
#include "engine/hash.h"
#include "kitchen/scenarios.h"
#include "kitchen/step.h"

namespace agent {
namespace {

using kitchen::Action;
using kitchen::ActionType;
using kitchen::make_action;

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "loadkit_" + name;
}

EpisodeLogHeader header(kitchen::TaskId task, const kitchen::KitchenConfig& cfg) {
  EpisodeLogHeader h;
  h.kitchen = kitchen::trace_header(task, cfg, 0);
  h.kitchen.policy = kitchen::TracePolicy::Agent;
  std::snprintf(h.kitchen.producer, sizeof h.kitchen.producer, "test");
  std::snprintf(h.agent, sizeof h.agent, "load");
  std::snprintf(h.preset, sizeof h.preset, "tiny");
  return h;
}

std::vector<std::uint8_t> file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(f), {});
}
void put_bytes(const std::string& path, const std::vector<std::uint8_t>& b) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// Logs `n` random-policy episodes of a 40-step kitchen; returns their final hashes.
std::vector<std::uint64_t> write_log(const std::string& path, const EpisodeLogHeader& h, int n) {
  auto sim = kitchen::make_trace_sim(h.kitchen);
  kitchen::RandomPolicy pol = kitchen::RandomPolicy::from_seed(77);
  std::vector<std::uint64_t> finals;
  auto log = std::make_unique<EpisodeLog>();
  episode_log_create(*log, path, h);
  for (int e = 0; e < n; ++e) {
    const std::uint64_t seed = pol.next_episode_seed();
    kitchen::sim_reset(*sim, seed);
    episode_log_begin(*log, seed);
    std::uint64_t final_hash = 0;
    {
      arena::AllocGuard guard;
      while (!sim->d.done) {
        const Action a = pol.draw(sim->d);
        episode_log_action(*log, a);
        kitchen::sim_step(*sim, a);
      }
      final_hash = kitchen::hash(sim->d);
      episode_log_end(*log, final_hash, EpisodeKind::Training, 40u * (e + 1));
      // stepping, logging and appending the record: no heap after the first episode
      if (e > 0) {
        EXPECT_EQ(guard.allocations(), 0) << "episode " << e;
      }
    }
    finals.push_back(final_hash);
    EXPECT_EQ(log->next_index, static_cast<std::uint32_t>(e + 1));
  }
  episode_log_close(*log);
  return finals;
}

kitchen::KitchenConfig short_kitchen() {
  kitchen::KitchenConfig cfg;
  cfg.max_steps = 40;
  return cfg;
}

// Byte offset where record k begins in a log of 40-action records.
std::size_t record_at(std::size_t header_bytes, int k) {
  return header_bytes + static_cast<std::size_t>(k) * (kEpisodeRecordFixedBytes + 2 * 40 + 8);
}

TEST(EpisodeLog, AppendReadBackAndReplay) {
  const std::string path = temp_path("episodes.bin");
  const EpisodeLogHeader h = header(kitchen::TaskId::ApplePlateTable, short_kitchen());
  const std::vector<std::uint64_t> finals = write_log(path, h, 3);
  EpisodeLogHeader rh;
  LoggedEpisode ep;
  std::string err;
  ASSERT_TRUE(read_logged_episode(path, 1, &rh, &ep, &err)) << err;
  EXPECT_EQ(rh.kitchen.task, kitchen::TaskId::ApplePlateTable);
  EXPECT_STREQ(rh.agent, "load");
  EXPECT_STREQ(rh.preset, "tiny");
  EXPECT_STREQ(rh.kitchen.producer, "test");
  EXPECT_EQ(ep.final_hash, finals[1]);
  EXPECT_EQ(ep.actions.size(), 40u);
  EXPECT_EQ(ep.step, 80u);
  const kitchen::EpisodeReplay r = replay_logged_episode(rh, ep, {});
  EXPECT_TRUE(r.match);
  EXPECT_FALSE(read_logged_episode(path, 3, &rh, &ep, &err));
  EXPECT_NE(err.find("3 complete episodes"), std::string::npos) << err;
}

TEST(EpisodeLog, ResumeCutsATornTailAndSaysSo) {
  const std::string path = temp_path("episodes_torn.bin");
  const EpisodeLogHeader h = header(kitchen::TaskId::ApplePlateTable, short_kitchen());
  write_log(path, h, 3);
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 5);  // a kill in the middle of record 2's write
  EpisodeLogHeader rh;
  LoggedEpisode ep;
  std::string err;
  EXPECT_TRUE(read_logged_episode(path, 1, &rh, &ep, &err)) << err;
  EXPECT_FALSE(read_logged_episode(path, 2, &rh, &ep, &err));
  auto log = std::make_unique<EpisodeLog>();
  const std::string note = episode_log_resume(*log, path, h, /*keep=*/2);
  EXPECT_NE(note.find("torn"), std::string::npos) << note;
  EXPECT_EQ(note.find('\n'), std::string::npos);
  EXPECT_EQ(log->next_index, 2u);
  episode_log_begin(*log, 123);
  episode_log_action(*log, make_action(ActionType::MoveAhead));
  episode_log_end(*log, 456);
  episode_log_close(*log);
  ASSERT_TRUE(read_logged_episode(path, 2, &rh, &ep, &err)) << err;
  EXPECT_EQ(ep.seed, 123u);
  // a torn fixed part (fewer bytes than a record header) is a torn tail too
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - (2 + 8 + 20));
  EXPECT_NE(episode_log_resume(*log, path, h, 2).find("torn"), std::string::npos);
  episode_log_close(*log);
}

TEST(EpisodeLog, ResumeKeepsOnlyTheRecordsItsCheckpointCounts) {
  const std::string path = temp_path("episodes_keep.bin");
  const EpisodeLogHeader h = header(kitchen::TaskId::ApplePlateTable, short_kitchen());
  const std::vector<std::uint64_t> finals = write_log(path, h, 3);
  auto log = std::make_unique<EpisodeLog>();
  const std::string note = episode_log_resume(*log, path, h, /*keep=*/1);
  EXPECT_NE(note.find("dropped 2"), std::string::npos) << note;
  EXPECT_EQ(log->next_index, 1u);
  episode_log_begin(*log, 9);
  episode_log_end(*log, 10);
  episode_log_close(*log);
  EpisodeLogHeader rh;
  LoggedEpisode ep;
  std::string err;
  ASSERT_TRUE(read_logged_episode(path, 1, &rh, &ep, &err)) << err;
  EXPECT_EQ(ep.seed, 9u);
  EXPECT_FALSE(read_logged_episode(path, 2, &rh, &ep, &err));
  ASSERT_TRUE(read_logged_episode(path, 0, &rh, &ep, &err)) << err;
  EXPECT_EQ(ep.final_hash, finals[0]);
  // another task's or agent's log is refused
  EXPECT_THROW(episode_log_resume(*log, path, header(kitchen::TaskId::FillCup, short_kitchen()), 1),
               FormatError);
  EpisodeLogHeader other_agent = h;
  std::snprintf(other_agent.agent, sizeof other_agent.agent, "oracle");
  EXPECT_THROW(episode_log_resume(*log, path, other_agent, 1), FormatError);
}

// Damage before the tail: a flipped bit in the first of four records, a changed action count
// or index. Each is refused in one line and the file is left exactly as it was (the old
// reader cut everything from the first bad record on and resumed).
TEST(EpisodeLog, DamageBeforeTheTailIsRefusedAndNothingIsTruncated) {
  const std::string path = temp_path("episodes_damage.bin");
  const EpisodeLogHeader h = header(kitchen::TaskId::ApplePlateTable, short_kitchen());
  write_log(path, h, 4);
  const std::vector<std::uint8_t> good = file_bytes(path);
  const std::size_t head = record_at(good.size(), 0) - record_at(0, 4);
  struct Case {
    const char* what;
    std::size_t at;   // byte to change
    bool reseal;      // recompute both record checksums after the change
    const char* why;  // expected in the message
  };
  const Case cases[] = {
      {"flipped action bit", record_at(head, 0) + kEpisodeRecordFixedBytes + 3, false, "checksum"},
      {"flipped seed bit", record_at(head, 0) + 24, false, "header checksum"},
      {"changed count", record_at(head, 1) + 12, false, "header checksum"},
      {"changed index", record_at(head, 2) + 4, false, "header checksum"},
      {"forged index", record_at(head, 2) + 4, true, "index"},
      {"forged kind", record_at(head, 1) + 8, true, "kind"},
  };
  for (const Case& c : cases) {
    std::vector<std::uint8_t> b = good;
    b[c.at] ^= 0x04;
    if (c.reseal) {
      const std::size_t r = record_at(head, static_cast<int>((c.at - head) / record_at(0, 1)));
      const std::uint64_t hs = engine::hash_bytes(b.data() + r, kEpisodeRecordFixedBytes - 8);
      std::memcpy(b.data() + r + kEpisodeRecordFixedBytes - 8, &hs, 8);
      const std::size_t body = kEpisodeRecordFixedBytes + 2 * 40;
      const std::uint64_t sum = engine::hash_bytes(b.data() + r, body);
      std::memcpy(b.data() + r + body, &sum, 8);
    }
    put_bytes(path, b);
    auto log = std::make_unique<EpisodeLog>();
    try {
      episode_log_resume(*log, path, h, /*keep=*/4);
      ADD_FAILURE() << c.what << ": accepted";
    } catch (const FormatError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(c.why), std::string::npos) << c.what << ": " << msg;
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
    EXPECT_EQ(file_bytes(path), b) << c.what << ": the log was changed";
    EpisodeLogHeader rh;
    LoggedEpisode ep;
    std::string err;
    EXPECT_FALSE(read_logged_episode(path, 3, &rh, &ep, &err)) << c.what;
  }
}

TEST(EpisodeLog, ResumeRefusesAShortMissingOrOldLog) {
  const std::string path = temp_path("episodes_short.bin");
  const EpisodeLogHeader h = header(kitchen::TaskId::ApplePlateTable, short_kitchen());
  write_log(path, h, 4);
  const std::vector<std::uint8_t> good = file_bytes(path);
  auto log = std::make_unique<EpisodeLog>();
  // truncated inside a record the checkpoint counts: refused, not mis-indexed
  std::filesystem::resize_file(path, good.size() - 50);
  EXPECT_THROW(episode_log_resume(*log, path, h, /*keep=*/4), FormatError);
  EXPECT_EQ(std::filesystem::file_size(path), good.size() - 50);  // nothing truncated
  // no log at all
  std::filesystem::remove(path);
  try {
    episode_log_resume(*log, path, h, 4);
    ADD_FAILURE() << "a missing log was accepted";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
  // a version-2 log (the format before per-record header checksums) says so
  std::vector<std::uint8_t> old = good;
  const std::uint32_t v2 = 2;
  std::memcpy(old.data() + 8, &v2, 4);
  put_bytes(path, old);
  try {
    episode_log_resume(*log, path, h, 4);
    ADD_FAILURE() << "an old log was accepted";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("version 2, this build reads 3"), std::string::npos)
        << e.what();
  }
}

TEST(EpisodeLog, CopyWritesTheCountedRecordsAtomically) {
  const std::string from = temp_path("episodes_from.bin"), to = temp_path("episodes_to.bin");
  const EpisodeLogHeader h = header(kitchen::TaskId::ApplePlateTable, short_kitchen());
  write_log(from, h, 3);
  std::filesystem::remove(to);
  const std::string note = episode_log_copy(from, to, h, 2);
  EXPECT_EQ(std::filesystem::file_size(to),
            record_at(std::filesystem::file_size(from), 2) - record_at(0, 3));
  EXPECT_FALSE(std::filesystem::exists(to + ".tmp"));
  EXPECT_NE(note.find("left out 1 record(s) written after the checkpoint"), std::string::npos)
      << note;
  EXPECT_EQ(episode_log_copy(from, to, h, 3), "");
  EXPECT_THROW(episode_log_copy(from, to, h, 4), FormatError);
  // a torn tail (a kill mid-write) is not copied, and the copy says so in one line
  std::vector<std::uint8_t> torn = file_bytes(from);
  torn.push_back(0);
  put_bytes(from, torn);
  const std::string cut = episode_log_copy(from, to, h, 3);
  EXPECT_NE(cut.find("left out a torn last record (1 bytes"), std::string::npos) << cut;
  EXPECT_EQ(cut.find('\n'), std::string::npos);
  EXPECT_EQ(std::filesystem::file_size(to), torn.size() - 1);
}

TEST(EpisodeLog, EndOnSuccessIsPartOfTheHeader) {
  const std::string path = temp_path("episodes_cfg.bin");
  kitchen::KitchenConfig cfg;
  cfg.end_on_success = false;
  const EpisodeLogHeader h = header(kitchen::TaskId::FillCup, cfg);
  {
    auto log = std::make_unique<EpisodeLog>();
    episode_log_create(*log, path, h);
    episode_log_begin(*log, 5);
    episode_log_action(*log, make_action(ActionType::LookDown));
    episode_log_end(*log, 0);
    episode_log_close(*log);
  }
  EpisodeLogHeader rh;
  LoggedEpisode ep;
  std::string err;
  ASSERT_TRUE(read_logged_episode(path, 0, &rh, &ep, &err)) << err;
  EXPECT_FALSE(rh.kitchen.cfg.end_on_success);
  // appending with the default config is appending to another kitchen: refused
  auto log = std::make_unique<EpisodeLog>();
  EXPECT_THROW(episode_log_resume(*log, path, header(kitchen::TaskId::FillCup, {}), 1),
               FormatError);
  episode_log_resume(*log, path, h, 1);  // the same config appends
  EXPECT_EQ(log->next_index, 1u);
  episode_log_close(*log);
}

// An evaluation runs while a training episode is open: each kind keeps its own open
// episode, records are indexed in the order they end, and each carries its kind and step.
TEST(EpisodeLog, EvaluationInsideATrainingEpisodeKeepsBoth) {
  const std::string path = temp_path("episodes_kinds.bin");
  kitchen::KitchenConfig cfg;
  cfg.max_steps = 30;
  const EpisodeLogHeader h = header(kitchen::TaskId::FillCup, cfg);
  auto train_sim = kitchen::make_trace_sim(h.kitchen),
       eval_sim = kitchen::make_trace_sim(h.kitchen);
  kitchen::RandomPolicy pol = kitchen::RandomPolicy::from_seed(5);
  auto log = std::make_unique<EpisodeLog>();
  episode_log_create(*log, path, h);
  kitchen::sim_reset(*train_sim, 21);
  episode_log_begin(*log, 21);
  for (int k = 0; k < 10; ++k) {  // the training episode is 10 steps in
    const Action a = pol.draw(train_sim->d);
    episode_log_action(*log, a);
    kitchen::sim_step(*train_sim, a);
  }
  kitchen::sim_reset(*eval_sim, 77);
  episode_log_begin(*log, 77, EpisodeKind::Evaluation);
  while (!eval_sim->d.done) {
    const Action a = pol.draw(eval_sim->d);
    episode_log_action(*log, a, EpisodeKind::Evaluation);
    kitchen::sim_step(*eval_sim, a);
  }
  episode_log_end(*log, kitchen::hash(eval_sim->d), EpisodeKind::Evaluation, /*step=*/10);
  while (!train_sim->d.done) {
    const Action a = pol.draw(train_sim->d);
    episode_log_action(*log, a);
    kitchen::sim_step(*train_sim, a);
  }
  episode_log_end(*log, kitchen::hash(train_sim->d), EpisodeKind::Training, /*step=*/30);
  episode_log_close(*log);
  EpisodeLogHeader rh;
  LoggedEpisode ep;
  std::string err;
  ASSERT_TRUE(read_logged_episode(path, 0, &rh, &ep, &err)) << err;
  EXPECT_EQ(ep.kind, EpisodeKind::Evaluation);
  EXPECT_EQ(ep.step, 10u);
  EXPECT_EQ(ep.seed, 77u);
  EXPECT_TRUE(replay_logged_episode(rh, ep, {}).match);
  ASSERT_TRUE(read_logged_episode(path, 1, &rh, &ep, &err)) << err;
  EXPECT_EQ(ep.kind, EpisodeKind::Training);
  EXPECT_EQ(ep.step, 30u);
  EXPECT_EQ(ep.actions.size(), 30u);
  EXPECT_TRUE(replay_logged_episode(rh, ep, {}).match);
}

}  // namespace
}  // namespace agent
