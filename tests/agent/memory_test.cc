#include "agent/memory.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "agent/serialize.h"
#include "arena/alloc_counter.h"
#include "tests/agent/tiny_config.h"

namespace {

using agent_test::make_frame;
using agent_test::tiny_layout;

// Frame tag of a stored frame, read back from its location (make_frame writes tag there).
int tag_of(const agent::ExperienceMemory& r, std::uint64_t seq) {
  return static_cast<int>(agent::memory_frame(r, seq).loc[0]);
}

TEST(ExperienceMemory, StoresFramesAndTransitionsByIndex) {
  const agent::MemoryLayout l = tiny_layout();
  agent::ExperienceMemory r;
  agent::memory_init(r, l, 16, 64, "test memory");
  auto f0 = make_frame(l, 2, 0), f1 = make_frame(l, 3, 1), f2 = make_frame(l, 0, 2);
  agent::memory_begin(r, f0.view(l));
  agent::memory_step(r, 8, 1, -0.04f, false, f1.view(l));
  agent::memory_step(r, 3, 0, 0.96f, true, f2.view(l));
  EXPECT_EQ(r.valid, 2u);
  EXPECT_EQ(agent::live_frames(r), 3u);
  const agent::FrameView v1 = agent::memory_frame(r, 1);
  EXPECT_EQ(v1.count, 3);
  EXPECT_EQ(0, std::memcmp(v1.ego, f1.ego.data(), l.ego_bytes));
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(0, std::memcmp(v1.patches + k * v1.patch_stride,
                             f1.patches.data() + k * l.patch_bytes, l.patch_bytes));
  EXPECT_EQ(r.act_type[agent::slot(r, 0)], 8);
  EXPECT_EQ(r.act_target[agent::slot(r, 0)], 1);
  EXPECT_FLOAT_EQ(r.reward[agent::slot(r, 1)], 0.96f);
  EXPECT_TRUE(r.flags[agent::slot(r, 1)] & agent::kTerminal);
  EXPECT_FALSE(r.flags[agent::slot(r, 0)] & agent::kTerminal);
  EXPECT_FALSE(r.flags[agent::slot(r, 2)] & agent::kValid);  // last frame: no transition
}

TEST(ExperienceMemory, OracleFeaturesRoundTrip) {
  const agent::MemoryLayout l = tiny_layout(true);
  agent::ExperienceMemory r;
  agent::memory_init(r, l, 8, 32, "oracle memory");
  auto f = make_frame(l, 3, 5);
  agent::memory_begin(r, f.view(l));
  const agent::FrameView v = agent::memory_frame(r, 0);
  ASSERT_NE(v.oracle, nullptr);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < agent::kOracleFloats; ++j)
      EXPECT_EQ(reinterpret_cast<const float*>(reinterpret_cast<const std::uint8_t*>(v.oracle) +
                                               k * v.oracle_stride)[j],
                f.oracle[k * agent::kOracleFloats + j]);
}

TEST(ExperienceMemory, EvictsOldestAndNeverSamplesEpisodeEnds) {
  const agent::MemoryLayout l = tiny_layout();
  agent::ExperienceMemory r;
  agent::memory_init(r, l, 10, 40, "ring");
  int tag = 0;
  // episodes of 4 frames (3 transitions) with mixed object counts
  for (int ep = 0; ep < 7; ++ep) {
    auto f = make_frame(l, tag % 4, tag);
    agent::memory_begin(r, f.view(l));
    ++tag;
    for (int t = 0; t < 3; ++t, ++tag) {
      auto g = make_frame(l, tag % 4, tag);
      agent::memory_step(r, static_cast<std::uint8_t>(t), 0, -0.04f, false, g.view(l));
    }
  }
  EXPECT_EQ(agent::live_frames(r), 10u);
  EXPECT_EQ(r.head, 28u);
  // next state of every sampled transition is the frame pushed right after it
  engine::Rng rng = engine::Rng::from_seed(3);
  for (int i = 0; i < 500; ++i) {
    std::uint64_t seq = 0;
    ASSERT_TRUE(agent::memory_sample(r, rng, &seq));
    ASSERT_GE(seq, r.tail);
    ASSERT_LT(seq + 1, r.head);
    EXPECT_NE(seq % 4, 3u) << "sampled the last frame of an episode";
    EXPECT_EQ(tag_of(r, seq + 1), tag_of(r, seq) + 1);
    EXPECT_EQ(agent::memory_frame(r, seq).count, tag_of(r, seq) % 4);
  }
}

TEST(ExperienceMemory, ObjectBudgetEvictsEarlyButKeepsContentsIntact) {
  const agent::MemoryLayout l = tiny_layout();
  agent::ExperienceMemory r;
  agent::memory_init(r, l, 50, 7, "small pool");  // 7 records for up to 50 frames
  auto f = make_frame(l, 3, 0);
  agent::memory_begin(r, f.view(l));
  for (int t = 1; t < 20; ++t) {
    auto g = make_frame(l, 3, t);
    agent::memory_step(r, 0, 0, 0.0f, false, g.view(l));
  }
  EXPECT_GT(r.evicted_early, 0u);
  EXPECT_LE(agent::live_frames(r), 2u);  // 3 records per frame, 7 records
  const agent::FrameView v = agent::memory_frame(r, r.head - 1);
  auto want = make_frame(l, 3, 19);
  EXPECT_EQ(0, std::memcmp(v.patches + 2 * v.patch_stride, want.patches.data() + 2 * l.patch_bytes,
                           l.patch_bytes));
}

TEST(ExperienceMemory, CopyEpisodeIntoSilBuffer) {
  const agent::MemoryLayout l = tiny_layout();
  agent::ExperienceMemory main, sil;
  agent::memory_init(main, l, 32, 128, "main");
  agent::memory_init(sil, l, 32, 128, "sil");
  auto f = make_frame(l, 1, 0);
  agent::memory_begin(main, f.view(l));
  auto g = make_frame(l, 2, 1);
  agent::memory_step(main, 0, 0, -0.04f, false, g.view(l));
  const std::uint64_t start = agent::memory_begin(main, make_frame(l, 2, 10).view(l));
  for (int t = 11; t < 14; ++t)
    agent::memory_step(main, 9, 1, t == 13 ? 0.96f : -0.04f, t == 13, make_frame(l, 2, t).view(l));
  agent::memory_copy_episode(main, start, sil);
  EXPECT_EQ(agent::live_frames(sil), 4u);
  EXPECT_EQ(sil.valid, 3u);
  EXPECT_EQ(tag_of(sil, 0), 10);
  EXPECT_TRUE(sil.flags[agent::slot(sil, 2)] & agent::kTerminal);
}

// The SIL return bound's input: the discounted return from a transition to its episode's
// success, defined only where a success ends the recorded episode.
TEST(ExperienceMemory, ReturnToSuccessSumsTheEpisodesDiscountedRewards) {
  const agent::MemoryLayout l = tiny_layout();
  agent::ExperienceMemory r;
  agent::memory_init(r, l, 16, 64, "test memory");
  auto f = make_frame(l, 1, 0);
  agent::memory_begin(r, f.view(l));                      // seq 0
  agent::memory_step(r, 0, 0, -0.04f, false, f.view(l));  // 0 -> 1
  agent::memory_step(r, 0, 0, -0.04f, false, f.view(l));  // 1 -> 2
  agent::memory_step(r, 8, 0, 1.0f, true, f.view(l));     // 2 -> 3, success
  agent::memory_begin(r, f.view(l));                      // seq 4: an open episode
  agent::memory_step(r, 0, 0, -0.04f, false, f.view(l));  // 4 -> 5
  const float g = 0.9f;
  float ret = 123.0f;
  ASSERT_TRUE(agent::memory_return_to_success(r, 2, g, &ret));
  EXPECT_FLOAT_EQ(ret, 1.0f);
  ASSERT_TRUE(agent::memory_return_to_success(r, 0, g, &ret));
  EXPECT_FLOAT_EQ(ret, static_cast<float>(-0.04 - 0.04 * 0.9 + 0.81));
  ret = 123.0f;
  EXPECT_FALSE(agent::memory_return_to_success(r, 3, g, &ret));  // the episode's last frame
  EXPECT_FALSE(agent::memory_return_to_success(r, 4, g, &ret));  // no success recorded
  EXPECT_EQ(ret, 123.0f);
}

TEST(ExperienceMemory, InsertAndSampleDoNotAllocate) {
  const agent::MemoryLayout l = tiny_layout();
  agent::ExperienceMemory r;
  agent::memory_init(r, l, 64, 128, "alloc");
  auto f = make_frame(l, 3, 1);
  const agent::FrameView v = f.view(l);
  engine::Rng rng = engine::Rng::from_seed(1);
  agent::memory_begin(r, v);
  for (int i = 0; i < 100; ++i) agent::memory_step(r, 1, 0, 0.0f, false, v);  // warm up
  arena::AllocGuard guard;
  std::uint64_t seq = 0;
  for (int i = 0; i < 1000; ++i) {
    agent::memory_step(r, 1, 0, 0.0f, i % 50 == 0, v);
    if (i % 50 == 0) agent::memory_begin(r, v);
    agent::memory_sample(r, rng, &seq);
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(ExperienceMemory, SaveLoadRoundTripsLiveContents) {
  const agent::MemoryLayout l = tiny_layout();
  agent::ExperienceMemory a, b;
  agent::memory_init(a, l, 12, 20, "a");
  agent::memory_init(b, l, 12, 20, "b");
  agent_test::push_frames(a, l, 30);
  const std::string path = ::testing::TempDir() + "replay_roundtrip.bin";
  {
    agent::Writer w;
    w.open(path);
    agent::memory_save(a, w);
    w.section_end();
    w.commit();
  }
  {
    agent::Reader rd(path);
    agent::memory_load(b, rd);
    rd.section_end();
  }
  EXPECT_EQ(agent::memory_hash(a), agent::memory_hash(b));
  EXPECT_EQ(tag_of(b, b.head - 1), 29);
  // a flipped byte is refused by the checksum
  std::FILE* fp = std::fopen(path.c_str(), "r+b");
  std::fseek(fp, 100, SEEK_SET);
  std::fputc(0x5a, fp);
  std::fclose(fp);
  agent::ExperienceMemory c;
  agent::memory_init(c, l, 12, 20, "c");
  EXPECT_THROW(
      {
        agent::Reader rd(path);
        agent::memory_load(c, rd);
        rd.section_end();
      },
      std::runtime_error);
  std::remove(path.c_str());
}

// Two memories whose storage starts with different garbage (what malloc hands out varies
// with MALLOC_PERTURB_ and heap history) hash and save the same bytes once the same frames
// went in: the records skipped at the ring's short tail are zeroed, not left as found.
void fill_storage(agent::ExperienceMemory& r, int byte) {
  std::memset(r.objs, byte, r.records * static_cast<std::size_t>(r.record_bytes));
  std::memset(r.ego, byte, static_cast<std::size_t>(r.frames) * r.layout.ego_bytes);
}

std::string saved_bytes(const agent::ExperienceMemory& r, const std::string& path) {
  {
    agent::Writer w;
    w.open(path);
    agent::memory_save(r, w);
    w.commit();
  }
  std::FILE* f = std::fopen(path.c_str(), "rb");
  std::string bytes;
  for (int c; (c = std::fgetc(f)) != EOF;) bytes.push_back(static_cast<char>(c));
  std::fclose(f);
  std::remove(path.c_str());
  return bytes;
}

TEST(ExperienceMemory, SkippedRecordsAreWrittenBeforeTheyAreSavedOrHashed) {
  agent::MemoryLayout none = tiny_layout(true);
  none.oracle = false;  // neither patches nor oracle: one placeholder byte per record
  for (const agent::MemoryLayout& l : {tiny_layout(), tiny_layout(true), none}) {
    agent::ExperienceMemory a, b;
    agent::memory_init(a, l, 12, 10, "a");
    agent::memory_init(b, l, 12, 10, "b");
    fill_storage(a, 0x00);
    fill_storage(b, 0x5a);
    for (agent::ExperienceMemory* r : {&a, &b}) {
      agent::memory_begin(*r, make_frame(l, 3, 0).view(l));
      // 3 + 3 + 3 records leave a 1-record tail that the next 3-object frame skips
      for (int t = 1; t < 7; ++t)
        agent::memory_step(*r, 1, 0, -0.04f, false, make_frame(l, 3, t).view(l));
    }
    ASSERT_GT(a.obj_head, 21u);  // the tail was skipped
    EXPECT_EQ(agent::memory_hash(a), agent::memory_hash(b)) << l.patch_bytes << l.oracle;
    const std::string dir = ::testing::TempDir();
    EXPECT_EQ(saved_bytes(a, dir + "replay_garbage_a.bin"),
              saved_bytes(b, dir + "replay_garbage_b.bin"))
        << l.patch_bytes << l.oracle;
  }
}

}  // namespace
