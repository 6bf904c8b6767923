// Small shapes for agent tests: the same code paths as the presets, a fraction of the cost.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "agent/agents.h"
#include "agent/memory.h"
#include "agent/train.h"
#include "nets/models.h"

namespace agent_test {

inline nets::ModelConfig tiny_net() {
  nets::ModelConfig c;
  c.preset = "tiny";
  c.max_objects = 3;
  c.ego_size = 12;
  c.patch = 8;
  c.ego.convs.push_back({4, 4, 4, 0});  // 12 -> 3
  c.ego.fc_out = 8;
  c.obj.convs.push_back({4, 4, 4, 0});  // 8 -> 2
  c.obj.fc_out = 8;
  c.loc_hidden = 8;
  c.loc_out = 8;
  c.oracle_hidden = 8;
  c.q_hidden = 16;
  c.d_k = 4;
  return c;
}

// A training run small enough for a unit test with every phase of a run: random steps,
// updates, SIL insertion attempts, two evaluations and checkpoints. Tests override only
// the fields their case is about.
inline agent::TrainConfig tiny_train_config(const std::string& agent_slug, const std::string& out) {
  agent::TrainConfig c;
  c.task = "fill-cup";
  c.agent = agent_slug;
  c.preset = "tiny";
  c.seed = 3;
  c.steps = 120;
  c.eval_every = 60;
  c.eval_frames = 30;
  c.learn_start = 20;
  c.update_every = 2;
  c.replay_frames = 1024;
  c.sil_frames = 1024;
  c.out = out;
  c.progress = false;
  return c;
}

inline agent::MemoryLayout tiny_layout(bool oracle = false) {
  agent::MemoryLayout l;
  l.ego_bytes = 12 * 12;
  l.patch_bytes = oracle ? 0 : 8 * 8;
  l.oracle = oracle;
  l.max_objects = 3;
  return l;
}

// Owns the bytes of one synthetic frame.
struct FrameBuf {
  std::vector<std::uint8_t> ego, patches;
  std::vector<float> loc, oracle;
  int count = 0;
  agent::FrameView view(const agent::MemoryLayout& l) const {
    agent::FrameView f;
    f.ego = ego.data();
    f.loc = loc.data();
    f.count = count;
    f.patches = patches.data();
    f.patch_stride = l.patch_bytes;
    f.oracle = oracle.data();
    f.oracle_stride = sizeof(float) * agent::kOracleFloats;
    return f;
  }
};

// Frame whose every byte derives from `tag` (so frames can be told apart after a copy).
inline FrameBuf make_frame(const agent::MemoryLayout& l, int count, int tag) {
  FrameBuf b;
  b.count = count;
  b.ego.resize(l.ego_bytes);
  for (int i = 0; i < l.ego_bytes; ++i) b.ego[i] = static_cast<std::uint8_t>(tag * 7 + i);
  b.loc.resize(6);
  for (int i = 0; i < 6; ++i) b.loc[i] = static_cast<float>(tag) + 0.1f * i;
  b.patches.resize(static_cast<std::size_t>(l.max_objects) * (l.patch_bytes + 1));
  for (std::size_t i = 0; i < b.patches.size(); ++i)
    b.patches[i] = static_cast<std::uint8_t>(tag * 13 + i * 3);
  b.oracle.resize(static_cast<std::size_t>(l.max_objects) * agent::kOracleFloats);
  for (std::size_t i = 0; i < b.oracle.size(); ++i) b.oracle[i] = static_cast<float>(tag * 100 + i);
  return b;
}

// The agent of a slug; an unknown slug throws, so a typo cannot test another agent.
inline agent::AgentSpec spec_of(const char* slug) {
  agent::AgentSpec s;
  if (!agent::parse_agent(slug, &s)) throw std::invalid_argument(std::string("agent ") + slug);
  return s;
}

// Pushes `frames` synthetic frames into r: an episode start, then frames - 1 transitions
// (every ninth one terminal, object counts 0..3).
inline void push_frames(agent::ExperienceMemory& r, const agent::MemoryLayout& l, int frames) {
  agent::memory_begin(r, make_frame(l, 2, 0).view(l));
  for (int t = 1; t < frames; ++t)
    agent::memory_step(r, static_cast<std::uint8_t>(t % 16), 0, -0.04f, t % 9 == 0,
                       make_frame(l, t % 4, t).view(l));
}

}  // namespace agent_test
