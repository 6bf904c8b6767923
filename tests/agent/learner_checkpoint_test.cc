// agent/learner_checkpoint.h: a learner's checkpoint section restores it bit for bit (weights,
// target, moments, RNGs, update count, auxiliary heads), and bytes of another network or agent
// are refused with one line.
#include "agent/learner_checkpoint.h"

#include <gtest/gtest.h>

#include <string>

#include "agent/serialize.h"
#include "tests/agent/sealed_sections.h"
#include "tests/agent/tiny_config.h"

namespace {

using agent_test::push_frames;
using agent_test::spec_of;
using agent_test::tiny_layout;
using agent_test::tiny_net;

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "loadkit_learner_checkpoint_" + name;
}

// A few updates on synthetic frames, so every saved part has moved from its initial value.
void train_a_little(agent::Learner& L) {
  const agent::MemoryLayout l = tiny_layout();
  agent::ExperienceMemory main, sil;
  agent::memory_init(main, l, 64, 192, "main");
  agent::memory_init(sil, l, 64, 192, "sil");
  push_frames(main, l, 40);
  for (int u = 0; u < 3; ++u) agent::update(L, main, sil);
}

void save(const agent::Learner& L, const std::string& path) {
  agent::Writer w;
  w.open(path);
  agent::learner_save(L, w);
  w.section_end();
  w.commit();
}

void load(agent::Learner& L, const std::string& path) {
  agent::Reader r(path);
  agent::learner_load(L, r);
  r.section_end();
  r.expect_end();
}

// Gradients are not saved (every update recomputes them from zero), so the loaded learner
// is compared by the bytes it saves again and by what it computes next.
TEST(LearnerCheckpoint, RestoresEveryPartBitForBit) {
  for (const char* slug : {"aodqn", "load", "cobra"}) {
    agent::Learner a(tiny_net(), spec_of(slug), agent::LearnerConfig{}, 1);
    train_a_little(a);
    const std::string path = temp_path(std::string("restores_") + slug + ".bin");
    save(a, path);
    agent::Learner b(tiny_net(), spec_of(slug), agent::LearnerConfig{}, 2);  // other init, rng
    ASSERT_NE(agent::weights_hash(a), agent::weights_hash(b)) << slug;
    load(b, path);
    EXPECT_EQ(agent::weights_hash(a), agent::weights_hash(b)) << slug;
    EXPECT_EQ(a.updates, b.updates) << slug;
    save(b, path + ".again");
    EXPECT_EQ(agent_test::read_bytes(path), agent_test::read_bytes(path + ".again")) << slug;
    // and they go on to compute the same thing
    train_a_little(a);
    train_a_little(b);
    EXPECT_EQ(agent::learner_hash(a), agent::learner_hash(b)) << slug;
  }
}

TEST(LearnerCheckpoint, AnotherNetworkOrAgentIsRefused) {
  agent::Learner a(tiny_net(), spec_of("load"), agent::LearnerConfig{}, 1);
  const std::string path = temp_path("refused_load.bin");
  save(a, path);
  nets::ModelConfig wider = tiny_net();
  wider.q_hidden = 32;
  agent::Learner other_net(wider, spec_of("load"), agent::LearnerConfig{}, 1);
  try {
    load(other_net, path);
    ADD_FAILURE() << "a checkpoint of another network configuration was accepted";
  } catch (const agent::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("network configuration differs"), std::string::npos)
        << e.what();
  }
  agent::Learner no_head(tiny_net(), spec_of("aodqn"), agent::LearnerConfig{}, 1);
  try {
    load(no_head, path);
    ADD_FAILURE() << "a checkpoint with an auxiliary head loaded into an agent without one";
  } catch (const agent::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("auxiliary head differs"), std::string::npos) << e.what();
  }
}

}  // namespace
