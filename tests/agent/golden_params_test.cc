// Golden regressions of learning (Box2D/Jolt style): the committed hash of every agent's
// parameters (online + target + auxiliary head, agent::weights_hash) after 200 updates from
// a fixed seed on fixed fill-cup frames, one line per agent slug. Any change in a layer, a
// loss, Adam, the sampling, the experience memory or the frames changes them.
//
// GOLDEN VALUES: tests/agent/golden/params_200_updates.txt. When a change is intentional,
// regenerate with scripts/regen_golden.sh (it runs this test with LOADKIT_REGEN_GOLDEN=1,
// which rewrites the file) and commit the new file with the change that caused it.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "agent/agents.h"
#include "agent/env.h"
#include "agent/learner.h"
#include "agent/memory.h"
#include "agent/train_config.h"
#include "engine/fingerprint.h"
#include "engine/hash.h"
#include "engine/rng.h"

namespace {

constexpr int kGoldenUpdates = 200;  // the 200 updates
constexpr int kFrames = 600;         // random-policy frames in the memory (> one episode)
constexpr int kBatch = 8;            // small: COBRA decodes every patch twice per sample
constexpr std::uint64_t kSeed = 1;

std::string golden_path() {
  return std::string(LOADKIT_SOURCE_DIR) + "/tests/agent/golden/params_200_updates.txt";
}

// The tiny preset (agent::net_config) on fill-cup frames of a uniform-random policy; the
// first episode is also copied to the SIL buffer so both sampling paths are used.
std::uint64_t params_after_updates(const agent::AgentSpec& spec) {
  nets::ModelConfig net = agent::net_config("tiny");
  net.patch = 32;
  agent::LearnerConfig lc = agent::learner_config_for(net);
  lc.batch = kBatch;
  agent::Learner L(net, spec, lc, kSeed);
  agent::Env env;
  agent::env_init(env, kitchen::TaskId::FillCup, net.patch);
  const agent::MemoryLayout layout =
      agent::env_layout(env, agent::uses_pixels(spec), !agent::uses_pixels(spec));
  agent::ExperienceMemory main, sil;
  agent::memory_init(main, layout, 1024, 1024 * agent::kObjectsPerFrameBudget, "replay buffer");
  agent::memory_init(sil, layout, 1024, 1024 * agent::kObjectsPerFrameBudget, "SIL buffer");
  engine::Rng explore = engine::Rng::from_seed(kSeed, 0x676f6c64ull /* "gold" */);
  std::uint64_t seeds = kSeed;
  agent::env_reset(env, engine::splitmix64(seeds));
  std::uint64_t start = agent::memory_begin(main, agent::env_frame(env));
  bool copied = false;
  for (int k = 0; k < kFrames; ++k) {
    const kitchen::Action a =
        agent::decode_action(agent::act(L, agent::env_frame(env), 1.0f, explore));
    const kitchen::StepResult r = agent::env_step(env, a);
    agent::memory_step(main, a.type, a.target, r.reward, r.success, agent::env_frame(env));
    if (r.done) {
      if (!copied) agent::memory_copy_episode(main, start, sil);
      copied = true;
      agent::env_reset(env, engine::splitmix64(seeds));
      start = agent::memory_begin(main, agent::env_frame(env));
    }
  }
  for (int u = 0; u < kGoldenUpdates; ++u) agent::update(L, main, sil);
  EXPECT_EQ(L.updates, static_cast<std::uint64_t>(kGoldenUpdates));
  EXPECT_GT(sil.valid, 0u);
  return agent::weights_hash(L);
}

std::vector<agent::AgentSpec> all_agents() {
  std::vector<agent::AgentSpec> v;
#define LK_X(id, slug, variant, input, aux, attn, label) \
  v.push_back(agent::agent_spec(agent::AgentId::id));
  LK_AGENTS(LK_X)
#undef LK_X
  return v;
}

TEST(GoldenParams, EveryAgentAfter200Updates) {
  std::map<std::string, std::uint64_t> got;
  for (const agent::AgentSpec& spec : all_agents()) {
    const auto t0 = std::chrono::steady_clock::now();
    got[spec.slug] = params_after_updates(spec);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("  %-16s %s  %.2f s\n", spec.slug, engine::hex64(got[spec.slug]).c_str(), s);
  }
  ASSERT_EQ(got.size(), static_cast<std::size_t>(agent::kNumAgents));

  if (std::getenv("LOADKIT_REGEN_GOLDEN") != nullptr) {
    const std::string path = golden_path(), tmp = path + ".tmp";
    {
      std::ofstream f(tmp);
      f << "# agent weights_hash after " << kGoldenUpdates
        << " updates (tiny preset, fill-cup, seed 1, batch " << kBatch
        << ")\n# regenerate: scripts/regen_golden.sh\n";
      for (const agent::AgentSpec& spec : all_agents())
        f << spec.slug << " " << engine::hex64(got[spec.slug]) << "\n";
    }
    std::filesystem::rename(tmp, path);
    GTEST_SKIP() << "regenerated " << path;
  }

  std::ifstream f(golden_path());
  ASSERT_TRUE(f) << "missing " << golden_path() << ": run scripts/regen_golden.sh";
  std::map<std::string, std::uint64_t> want;
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string slug, h;
    in >> slug >> h;
    want[slug] = std::stoull(h, nullptr, 16);
  }
  const char* how =
      " (if this change is intentional, regenerate with scripts/regen_golden.sh and commit "
      "tests/agent/golden/params_200_updates.txt)";
  ASSERT_EQ(want.size(), got.size()) << "golden file incomplete" << how;
  for (const auto& [slug, h] : got) {
    ASSERT_TRUE(want.count(slug)) << "no golden entry for " << slug << how;
    EXPECT_EQ(engine::hex64(h), engine::hex64(want[slug])) << slug << ": parameters" << how;
  }
}

// Within one binary the same run gives the same parameters (the first tier), and the
// updates do change them (a golden of untrained weights would test nothing).
TEST(GoldenParams, SameRunTwiceAndUpdatesMatter) {
  const agent::AgentSpec& spec = agent::agent_spec(agent::AgentId::Load);
  EXPECT_EQ(params_after_updates(spec), params_after_updates(spec));
  nets::ModelConfig net = agent::net_config("tiny");
  net.patch = 32;
  agent::LearnerConfig lc = agent::learner_config_for(net);
  lc.batch = kBatch;
  const agent::Learner untrained(net, spec, lc, kSeed);
  EXPECT_NE(agent::weights_hash(untrained), params_after_updates(spec));
}

}  // namespace
