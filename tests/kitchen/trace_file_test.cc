// kitchen/trace_file.h: record -> file -> load round trips on every task and replays, the loader
// refuses damaged bytes with a reason, and the kitchen config flags word leaves a default
// trace's bytes as they were.
#include "kitchen/trace_file.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/hash.h"
#include "kitchen/replay.h"
#include "kitchen/solver.h"
#include "kitchen/trace.h"

namespace kitchen {
namespace {

std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "loadkit_trace_file_test";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// Fixes the trailing checksum after a deliberate edit, so the deeper checks are reached.
void reseal(std::vector<std::uint8_t>& b) {
  const std::uint64_t sum = engine::hash_bytes(b.data(), b.size() - 8);
  std::memcpy(b.data() + b.size() - 8, &sum, 8);
}

TEST(TraceFile, RecordSaveLoadReplayEveryTask) {
  for (int ti = 0; ti < kNumTasks; ++ti) {
    const TaskId task = static_cast<TaskId>(ti);
    const Trace t = record_random(trace_header(task, {}, 11 + ti), 120);
    ASSERT_EQ(t.steps.size(), 120u);
    const std::string path = temp_path(std::string(task_slug(task)) + ".trace");
    save_trace(t, path);
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
    Trace u;
    std::string err;
    ASSERT_TRUE(load_trace(path, &u, &err)) << err;
    EXPECT_EQ(u.header.task, task);
    EXPECT_EQ(u.header.seed, 11u + ti);
    ASSERT_EQ(u.steps.size(), t.steps.size());
    for (std::size_t k = 0; k < t.steps.size(); ++k) {
      EXPECT_EQ(u.steps[k].data_hash, t.steps[k].data_hash);
      EXPECT_EQ(u.steps[k].obs_hash, t.steps[k].obs_hash);
      EXPECT_EQ(u.steps[k].action.type, t.steps[k].action.type);
    }
    const ReplayResult r = replay_trace(u, {});
    EXPECT_FALSE(r.diverged) << task_slug(task) << "\n" << r.report;
    EXPECT_EQ(r.steps, 120);
  }
}

TEST(TraceFile, RenderedVisibilityRoundTrips) {
  KitchenConfig cfg;
  cfg.visibility = Visibility::Rendered;
  const Trace t = record_random(trace_header(TaskId::ToastBread, cfg, 9), 60);
  std::vector<std::uint8_t> b = serialize_trace(t);
  Trace u;
  std::string err;
  ASSERT_TRUE(parse_trace(b.data(), b.size(), &u, &err)) << err;
  const ReplayResult r = replay_trace(u, {});
  EXPECT_FALSE(r.diverged) << r.report;
}

TEST(TraceFile, DamagedBytesAreRefusedWithAReason) {
  const Trace t = record_random(trace_header(TaskId::SliceBread, {}, 2), 30);
  const std::vector<std::uint8_t> good = serialize_trace(t);
  Trace u;
  std::string err;
  ASSERT_TRUE(parse_trace(good.data(), good.size(), &u, &err)) << err;

  std::vector<std::uint8_t> b = good;
  b[b.size() / 2] ^= 0x10;
  EXPECT_FALSE(parse_trace(b.data(), b.size(), &u, &err));
  EXPECT_NE(err.find("checksum"), std::string::npos) << err;

  b = good;
  b.resize(b.size() - 100);
  EXPECT_FALSE(parse_trace(b.data(), b.size(), &u, &err));

  b = good;
  b[0] = 'X';
  EXPECT_FALSE(parse_trace(b.data(), b.size(), &u, &err));
  EXPECT_NE(err.find("magic"), std::string::npos) << err;

  // version 2 with a valid checksum
  b = good;
  b[8] = 2;
  reseal(b);
  EXPECT_FALSE(parse_trace(b.data(), b.size(), &u, &err));
  EXPECT_NE(err.find("version"), std::string::npos) << err;

  // another build's layout hash (offset 24: magic, version, config flags, fingerprint)
  b = good;
  b[24] ^= 1;
  reseal(b);
  EXPECT_FALSE(parse_trace(b.data(), b.size(), &u, &err));
  EXPECT_NE(err.find("layout"), std::string::npos) << err;

  // a huge step count is refused before anything is reserved
  b = good;
  const std::size_t count_at = 8 + 8 + 8 + 8 + 4 + 4 * 4 + 8 + kTraceProducerBytes + 16;
  const std::uint32_t huge = 0xFFFFFFF0u;
  std::memcpy(b.data() + count_at, &huge, 4);
  reseal(b);
  EXPECT_FALSE(parse_trace(b.data(), b.size(), &u, &err));
  EXPECT_NE(err.find("step count"), std::string::npos) << err;

  // a recorded hash that the delta does not rebuild
  b = good;
  b[count_at - 16] ^= 1;  // initial_data_hash
  reseal(b);
  EXPECT_FALSE(parse_trace(b.data(), b.size(), &u, &err));
  EXPECT_NE(err.find("does not match"), std::string::npos) << err;

  EXPECT_FALSE(load_trace(temp_path("does-not-exist.trace"), &u, &err));
}

// KitchenConfig::end_on_success and the layout live in the header word after the version
// (0 = what files had before them: older traces read as they were recorded).
constexpr std::size_t kFlagsAt = 12;  // magic 8, version 4
constexpr std::uint32_t kLayout2Bits = 1u << 1;

TEST(TraceFile, EndOnSuccessIsRecordedInTheConfigFlags) {
  const std::size_t flags_at = kFlagsAt;
  std::uint32_t flags = 0xFFFFFFFFu;
  const Trace def = record_random(trace_header(TaskId::FillCup, {}, 3), 20);
  std::vector<std::uint8_t> b = serialize_trace(def);
  std::memcpy(&flags, b.data() + flags_at, 4);
  EXPECT_EQ(flags, kLayout2Bits);
  Trace u;
  std::string err;
  ASSERT_TRUE(parse_trace(b.data(), b.size(), &u, &err)) << err;
  EXPECT_TRUE(u.header.cfg.end_on_success);

  KitchenConfig cfg;
  cfg.end_on_success = false;
  cfg.max_steps = 300;
  SolveResult solved{};
  const Trace t = record_scripted(trace_header(TaskId::FillCup, cfg, 1), 300, &solved);
  EXPECT_TRUE(solved.success) << solved.failure;
  b = serialize_trace(t);
  std::memcpy(&flags, b.data() + flags_at, 4);
  EXPECT_EQ(flags, 1u | kLayout2Bits);
  ASSERT_TRUE(parse_trace(b.data(), b.size(), &u, &err)) << err;
  EXPECT_FALSE(u.header.cfg.end_on_success);
  EXPECT_EQ(serialize_trace(u), b);
  EXPECT_FALSE(replay_trace(u, {}).diverged);
  Trace flipped = t;
  flipped.header.cfg.end_on_success = true;
  const TraceDiff dd = diff_traces(t, flipped);
  EXPECT_TRUE(dd.header_differs);
  EXPECT_NE(dd.header_report.find("kitchen config"), std::string::npos) << dd.header_report;

  // episodes end at the time limit only: the random trace restarts none within it
  const Trace r = record_random(trace_header(TaskId::FillCup, cfg, 3), 300);
  int resets = 0;
  for (const TraceStep& s : r.steps) resets += (s.flags & kStepReset) != 0;
  EXPECT_EQ(resets, 0);
  EXPECT_FALSE(replay_trace(r, {}).diverged);

  flags = 1u << 5;  // an unknown setting
  std::memcpy(b.data() + flags_at, &flags, 4);
  reseal(b);
  EXPECT_FALSE(parse_trace(b.data(), b.size(), &u, &err));
  EXPECT_NE(err.find("config flags"), std::string::npos) << err;
}

// A trace replays in the layout it was recorded in; layout 1's traces keep the bytes traces
// had before layouts were recorded, and a layout this build lacks is refused in one line.
TEST(TraceFile, TheLayoutIsRecordedInTheConfigFlags) {
  KitchenConfig first;
  first.layout = kFirstLayout;
  const Trace t1 = record_random(trace_header(TaskId::SliceBread, first, 5), 200);
  const Trace t2 = record_random(trace_header(TaskId::SliceBread, {}, 5), 200);
  EXPECT_NE(t1.initial_data_hash, t2.initial_data_hash);  // the knife is elsewhere
  std::vector<std::uint8_t> b = serialize_trace(t1);
  std::uint32_t flags = 0xFFFFFFFFu;
  std::memcpy(&flags, b.data() + kFlagsAt, 4);
  EXPECT_EQ(flags, 0u);
  Trace u;
  std::string err;
  ASSERT_TRUE(parse_trace(b.data(), b.size(), &u, &err)) << err;
  EXPECT_EQ(u.header.cfg.layout, kFirstLayout);
  EXPECT_FALSE(replay_trace(u, {}).diverged);
  const TraceDiff dd = diff_traces(t1, t2);
  EXPECT_NE(dd.header_report.find("kitchen config"), std::string::npos) << dd.header_report;

  flags = static_cast<std::uint32_t>(kLatestLayout) << 1;  // layout kLatestLayout + 1
  std::memcpy(b.data() + kFlagsAt, &flags, 4);
  reseal(b);
  EXPECT_FALSE(parse_trace(b.data(), b.size(), &u, &err));
  EXPECT_NE(err.find("layout 3 does not exist (this build has 1 to 2)"), std::string::npos) << err;
}

}  // namespace
}  // namespace kitchen
