// agent/run_checkpoint.h: the header's field list (LK_TRAIN_CONFIG) drives write, read
// and config.txt alike; older versions read with their missing fields' defaults; a
// checkpoint's learner gets the run's learning settings.
#include "agent/run_checkpoint.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>

#include "agent/run.h"
#include "agent/serialize.h"
#include "agent/slim_checkpoint.h"
#include "agent/train.h"
#include "kitchen/data.h"
#include "tests/agent/old_run_headers.h"
#include "tests/agent/sealed_sections.h"
#include "tests/agent/tiny_config.h"

namespace {

std::string fresh_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "loadkit_run_checkpoint_" + name;
  std::system(("rm -rf '" + d + "' && mkdir -p '" + d + "'").c_str());
  return d;
}

bool same(const agent::EpsilonSchedule& a, const agent::EpsilonSchedule& b) {
  return a.start == b.start && a.end == b.end && a.fraction == b.fraction;
}
template <class T>
bool same(const T& a, const T& b) {
  return a == b;
}

// every recorded field away from its default (and valid, since reading validates)
agent::TrainConfig unusual_config() {
  agent::TrainConfig c;
  c.task = "toast-bread";
  c.agent = "oracle";
  c.preset = "tiny";
  c.protocol = "results";
  c.seed = 77;
  c.steps = 12345;
  c.eval_every = 678;
  c.eval_frames = 91;
  c.eval_epsilon = 0.25f;
  c.learn_start = 321;
  c.update_every = 3;
  c.epsilon.start = 0.9f;
  c.epsilon.end = 0.05f;
  c.epsilon.fraction = 0.3f;
  c.epsilon_from_first_success = true;
  c.lr = 3e-4f;
  c.target_tau = 0.02f;
  c.q_init = -1.5f;
  c.model_temperature = 0.5f;
  c.sil_return_bound = true;
  c.td_target_bound = true;
  c.replay_frames = 2048;
  c.sil_frames = 4096;
  c.patch = 64;
  c.visibility = "rendered";
  c.layout = kitchen::kFirstLayout;
  return c;
}

TEST(RunCheckpoint, HeaderWritesReadsAndListsEveryField) {
  const agent::TrainConfig c = unusual_config(), d;
  const std::string path = fresh_dir("header") + "/h.bin";
  {
    agent::Writer w;
    w.open(path);
    agent::write_run_header(c, w);
    w.commit();
  }
  agent::Reader r(path);
  std::uint32_t version = 0;
  const agent::TrainConfig back = agent::read_run_header(r, &version);
  EXPECT_EQ(version, agent::kRunVersion);
  const std::string text = agent::config_text(c);
  std::istringstream lines(text);
  std::string line;
#define LK_X(name, since)                                                                   \
  EXPECT_FALSE(same(c.name, d.name)) << #name " keeps its default: the test cannot see it"; \
  EXPECT_TRUE(same(back.name, c.name)) << #name " does not read back as written";           \
  ASSERT_TRUE(std::getline(lines, line));                                                   \
  EXPECT_EQ(line.rfind(#name " ", 0), 0u) << "config.txt line " << line << " is not " #name;
  LK_TRAIN_CONFIG(LK_X)
#undef LK_X
  EXPECT_FALSE(std::getline(lines, line)) << "config.txt has a line the list does not: " << line;
  EXPECT_NE(text.find("\nprotocol results\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nepsilon 0.9 -> 0.05 over 0.3 of the steps\n"), std::string::npos);
  EXPECT_NE(text.find("\nsil_return_bound 1\n"), std::string::npos);
  EXPECT_NE(text.find("\nepsilon_from_first_success 1\n"), std::string::npos);
  // off, the setting has no line: config.txt is the one earlier builds wrote
  agent::TrainConfig off = c;
  off.epsilon_from_first_success = false;
  EXPECT_EQ(agent::config_text(off).find("epsilon_from_first_success"), std::string::npos);
  EXPECT_NE(text.find("\ntd_target_bound 1\n"), std::string::npos);
  off.td_target_bound = false;
  EXPECT_EQ(agent::config_text(off).find("td_target_bound"), std::string::npos);
}

// A version-8 header (before the protocol's name, the visibility and the layout) still
// reads; its protocol is the one its settings are exactly, its visibility the rendered pixel
// count, its layout the first (the defaults of new runs are other values).
TEST(RunCheckpoint, Version8HeadersReadWithTheirSettingsProtocol) {
  const std::string dir = fresh_dir("v8");
  for (const bool results : {true, false}) {
    agent::TrainConfig c = agent_test::tiny_train_config("load", "");
    if (results) {
      c.update_every = 4;
      c.lr = 1e-4f;
      c.target_tau = 0.005f;
      c.model_temperature = 0.05f;
      c.sil_return_bound = true;
    }
    const std::string path = dir + (results ? "/results.bin" : "/other.bin");
    agent_test::write_old_run_header(path, c, 8);
    agent::Reader r(path);
    std::uint32_t version = 0;
    const agent::TrainConfig back = agent::read_run_header(r, &version);
    EXPECT_EQ(version, 8u);
    EXPECT_EQ(back.protocol, results ? "results" : "paper");
    EXPECT_EQ(back.lr, c.lr);
    EXPECT_EQ(back.sil_return_bound, c.sil_return_bound);
    EXPECT_EQ(back.visibility, "rendered");         // the only mode before version 10
    EXPECT_EQ(back.layout, kitchen::kFirstLayout);  // the only layout before version 11
    EXPECT_FALSE(back.epsilon_from_first_success);  // the schedule ran from step 0 before 12
    EXPECT_FALSE(back.td_target_bound);             // targets were unbounded before 13
  }
}

TEST(RunCheckpoint, UnknownProtocolInAFileIsRefused) {
  agent::TrainConfig c = unusual_config();
  c.protocol = "nonesuch";
  const std::string path = fresh_dir("unknown") + "/h.bin";
  {
    agent::Writer w;
    w.open(path);
    agent::write_run_header(c, w);
    w.commit();
  }
  agent::Reader r(path);
  try {
    agent::read_run_header(r);
    ADD_FAILURE() << "an unknown protocol was read";
  } catch (const agent::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown protocol 'nonesuch'"), std::string::npos)
        << e.what();
  }
}

// The learner acting or encoding from a checkpoint (policy, probe) is the training's:
// the same weights and the run's learning settings.
TEST(RunCheckpoint, CheckpointLearnerHasTheRunsSettings) {
  const std::string dir = fresh_dir("learner") + "/run";
  agent::TrainConfig c = agent_test::tiny_train_config("load", dir);
  c.steps = c.eval_every = 60;
  c.lr = 1e-4f;
  c.target_tau = 0.005f;
  c.q_init = -1.0f;
  c.model_temperature = 0.05f;
  c.sil_return_bound = true;
  const agent::TrainResult t = agent::train(c);
  const agent::CheckpointLearner p = agent::read_checkpoint_learner(dir + "/checkpoint.bin");
  EXPECT_EQ(agent::weights_hash(*p.learner), t.weights_hash);
  EXPECT_EQ(p.learner->cfg.adam.lr, 1e-4f);
  EXPECT_EQ(p.learner->cfg.tau, 0.005f);
  EXPECT_EQ(p.learner->cfg.q_init, -1.0f);
  EXPECT_EQ(p.learner->cfg.model.temperature, 0.05f);
  EXPECT_TRUE(p.learner->cfg.sil_return_bound);
}

// What the file says is checked before it is used: with the section checksums recomputed,
// a header asking for huge buffers or a huge budget, a state step beyond the budget or one
// that the stored replay buffer contradicts, and bytes after the last section are refused in one
// line (the reader used to allocate ~74 TB for the first, run forever on the second and
// accept the rest).
TEST(RunCheckpoint, ForgedCountsStepsAndTrailingBytesAreRefused) {
  const std::string dir = fresh_dir("forged") + "/run";
  agent::TrainConfig c = agent_test::tiny_train_config("aodqn", dir);
  agent::train(c);
  const std::string path = dir + "/checkpoint.bin";
  const std::string good = agent_test::read_bytes(path);
  const std::vector<std::size_t> ends = agent_test::section_ends(good);
  ASSERT_EQ(ends.size(), 5u);  // header, learner, state, replay buffer, SIL buffer
  const auto refusal = [&](const std::string& bytes) -> std::string {
    agent_test::write_bytes(path, bytes);
    try {
      agent::Run run;
      agent::LoadedRun loaded;
      agent::load_run(run, dir, false, loaded);
    } catch (const agent::FormatError& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
      return e.what();
    }
    return "accepted";
  };
  // what eval, record and probe read: the same state checks as a resume
  const auto policy_refusal = [&](const std::string& bytes) -> std::string {
    agent_test::write_bytes(path, bytes);
    try {
      agent::read_checkpoint_learner(path);
    } catch (const agent::FormatError& e) {
      return e.what();
    }
    return "accepted";
  };
  // a header of another configuration, in front of the file's other sections
  const auto with_header = [&](const agent::TrainConfig& h) {
    const std::string tmp = dir + "/header.bin";
    {
      agent::Writer w;
      w.open(tmp);
      agent::write_run_header(h, w);
      w.commit();
    }
    return agent_test::read_bytes(tmp) + good.substr(ends[0] + 8);
  };
  agent::TrainConfig huge = c;
  huge.replay_frames = 0xFFFFFFFFu;
  EXPECT_NE(refusal(with_header(huge)).find("replay_frames 4294967295 over its cap"),
            std::string::npos);
  huge = c;
  huge.sil_frames = 0xFFFFFFF0u;
  EXPECT_NE(refusal(with_header(huge)).find("sil_frames"), std::string::npos);
  huge = c;
  huge.task = "toast-bread\nloadkit: accepted";  // a refusal echoing it would take two lines
  EXPECT_NE(refusal(with_header(huge)).find("malformed configuration (task)"), std::string::npos);
  huge = c;
  huge.steps = ~0ull - 15;
  EXPECT_NE(refusal(with_header(huge)).find("steps 18446744073709551600 over its cap"),
            std::string::npos);
  // the state's step (its first field)
  for (const std::uint64_t step :
       {std::uint64_t{~0ull - 15}, std::uint64_t{0}, std::uint64_t{30}}) {
    std::string b = good;
    std::memcpy(&b[agent_test::section_begin(ends, 2)], &step, 8);
    agent_test::reseal(b, ends);
    const std::string why = refusal(b);
    EXPECT_NE(why.find("malformed state (step " + std::to_string(step)), std::string::npos) << why;
    if (step > c.steps) {  // (the policy reader does not read the buffers)
      EXPECT_EQ(policy_refusal(b), why);
    }
  }
  EXPECT_NE(refusal(good + std::string(8, '\0')).find("8 trailing bytes"), std::string::npos);
  // the kitchen state behind the state's counters: a held object that is not held
  {
    constexpr std::size_t kStateBytes = 0
#define LK_X(name, T, since) +sizeof(T)
        LK_TRAIN_STATE(LK_X)
#undef LK_X
        ;
    std::string b = good;
    const std::size_t at = agent_test::section_begin(ends, 2) + kStateBytes;
    auto d = std::make_unique<kitchen::Data>();
    std::memcpy(d.get(), &b[at], sizeof(kitchen::Data));
    d->held_id = 3;
    for (int i = 0; i < kitchen::kMaxObjects; ++i) d->held[i] = 0;
    std::memcpy(&b[at], d.get(), sizeof(kitchen::Data));
    agent_test::reseal(b, ends);
    const std::string why = refusal(b);
    EXPECT_NE(why.find("malformed kitchen state (held_id 3"), std::string::npos) << why;
    // the state's last field, the first success's step: past the step, or set without a
    // success (this run has none)
    for (const std::uint64_t first : {std::uint64_t{~0ull}, std::uint64_t{7}}) {
      std::string f = good;
      std::memcpy(&f[at - 8], &first, 8);
      agent_test::reseal(f, ends);
      const std::string first_why = refusal(f);
      EXPECT_NE(first_why.find("malformed state (first success"), std::string::npos) << first_why;
      EXPECT_EQ(policy_refusal(f), first_why);
    }
  }
  EXPECT_EQ(refusal(good), "accepted");
  EXPECT_EQ(policy_refusal(good), "accepted");
}

namespace {

// Where a header's one-byte setting is: the first byte at which the header of `path` and
// the same header with the setting turned on differ (it is 0 in `path`).
std::size_t setting_byte(const std::string& path, const std::string& b, std::size_t header_end,
                         void (*turn_on)(agent::TrainConfig&)) {
  agent::Reader r(path);
  agent::TrainConfig h = agent::read_run_header(r);
  turn_on(h);
  const std::string tmp = path + ".on";
  {
    agent::Writer w;
    w.open(tmp);
    agent::write_run_header(h, w);
    w.commit();
  }
  const std::string on = agent_test::read_bytes(tmp);
  std::size_t at = 0;
  while (at < header_end && on[at] == b[at]) ++at;
  EXPECT_LT(at, header_end);
  EXPECT_EQ(b[at], '\0');
  return at;
}

}  // namespace

// Checkpoints of versions 11 and 12 resume. A version-12 header has no td_target_bound,
// which reads as off; a version-11 one has no epsilon_from_first_success either and its
// state no first_success_step, which read as off and 0. Every other field reads as
// written. Made from a current file: the version set back and those fields cut out.
TEST(RunCheckpoint, Version11And12CheckpointsResumeWithoutTheLaterSettings) {
  for (const std::uint32_t version : {11u, 12u}) {
    const std::string dir = fresh_dir("v" + std::to_string(version)) + "/run";
    agent::TrainConfig c = agent_test::tiny_train_config("oracle", dir);
    c.task = "toast-bread";
    c.seed = 5;  // a random run of this seed succeeds in its first 3,000 steps
    c.steps = c.eval_every = 3000;
    c.learn_start = 3000;  // no update
    agent::train(c);
    const std::string path = dir + "/checkpoint.bin";
    std::string b = agent_test::read_bytes(path);
    std::vector<std::size_t> ends = agent_test::section_ends(b);
    auto cut = [&](std::size_t at, std::size_t n, int first_section) {
      b.erase(at, n);
      for (std::size_t i = static_cast<std::size_t>(first_section); i < ends.size(); ++i)
        ends[i] -= n;
    };
    cut(setting_byte(path, b, ends[0], [](agent::TrainConfig& h) { h.td_target_bound = true; }), 1,
        0);
    if (version == 11) {
      cut(setting_byte(path, b, ends[0],
                       [](agent::TrainConfig& h) { h.epsilon_from_first_success = true; }),
          1, 0);
      // the state's last field
      constexpr std::size_t kStateBytes = 0
#define LK_X(name, T, since) +sizeof(T)
          LK_TRAIN_STATE(LK_X)
#undef LK_X
          ;
      const std::size_t field = agent_test::section_begin(ends, 2) + kStateBytes - 8;
      std::uint64_t first = 0;
      std::memcpy(&first, &b[field], 8);
      ASSERT_GT(first, 0u) << "the reference run has no training success to lose";
      cut(field, 8, 2);
    }
    std::memcpy(&b[8], &version, 4);  // after the 8-byte magic
    agent_test::reseal(b, ends);
    agent_test::write_bytes(path, b);
    agent::Run run;
    agent::LoadedRun loaded;
    agent::load_run(run, dir, false, loaded);
    EXPECT_EQ(run.st.step, 3000u) << version;
    EXPECT_GT(run.st.successes, 0u) << version;
    EXPECT_FALSE(run.cfg.td_target_bound) << version;
    EXPECT_FALSE(run.cfg.epsilon_from_first_success) << version;
    if (version == 11)
      EXPECT_EQ(run.st.first_success_step, 0u);
    else
      EXPECT_GT(run.st.first_success_step, 0u);
  }
}

// The policy reader (eval, explain, record --policy, probe) verifies the whole file as
// resume does: damage after the learner section and bytes after the last section are refused
// in one line naming the file, for a full and a slim checkpoint.
TEST(RunCheckpoint, PolicyReaderVerifiesTheWholeFile) {
  const std::string dir = fresh_dir("policy_whole") + "/run";
  agent::TrainConfig c = agent_test::tiny_train_config("aodqn", dir);
  agent::train(c);
  const std::string slim = fresh_dir("policy_whole_slim") + "/run";
  agent::slim_checkpoint(dir, slim);
  for (const std::string& run : {dir, slim}) {
    const std::string path = run + "/checkpoint.bin";
    const std::string good = agent_test::read_bytes(path);
    const std::vector<std::size_t> ends = agent_test::section_ends(good);
    ASSERT_GE(ends.size(), 3u);
    const auto refusal = [&](const std::string& bytes) -> std::string {
      agent_test::write_bytes(path, bytes);
      try {
        agent::read_checkpoint_learner(path);
      } catch (const agent::FormatError& e) {
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        return e.what();
      }
      return "accepted";
    };
    // a flipped bit in the last section (the SIL buffer, or a slim copy's state) and in the
    // state section just after the learner
    for (const std::size_t at : {ends.back() - 1, agent_test::section_begin(ends, 2) + 3}) {
      std::string b = good;
      b[at] = static_cast<char>(b[at] ^ 0x10);
      EXPECT_NE(refusal(b).find("checksum mismatch"), std::string::npos) << run << " " << at;
    }
    EXPECT_NE(refusal(good + std::string(1, '\0')).find("1 trailing bytes"), std::string::npos)
        << run;
    EXPECT_NE(refusal(good + good).find("trailing bytes"), std::string::npos) << run;
    EXPECT_NE(refusal(good.substr(0, good.size() - 9)).find("truncated"), std::string::npos) << run;
    EXPECT_EQ(refusal(good), "accepted") << run;
  }
}

}  // namespace
