// The kitchen as the agent sees it: model, data, renderer and the current observation.
//
//   agent::Env env;
//   agent::env_init(env, kitchen::TaskId::FillCup, /*patch=*/32);  // allocates once
//   agent::env_reset(env, seed);                    // reset + observe
//   agent::FrameView f = agent::env_frame(env);     // views into env.obs
//   kitchen::StepResult r = agent::env_step(env, action);   // step + observe, no heap
//
// Visible objects come from the rendered instance buffer: interactable objects covering more
// than 50 pixels of the 300x300 frame (Visibility::Rendered, this overload's), or whose pixels'
// bounding box does (RenderedBox, the paper's rule; a run's kitchen_config_of).
#pragma once

#include <cstdint>
#include <memory>

#include "agent/memory.h"
#include "kitchen/action.h"
#include "kitchen/data.h"
#include "kitchen/model.h"
#include "kitchen/observation.h"
#include "kitchen/render.h"

namespace agent {

struct Env {
  std::unique_ptr<kitchen::Model> model;
  std::unique_ptr<kitchen::Data> data;
  std::unique_ptr<kitchen::Renderer> renderer;
  std::unique_ptr<kitchen::Observation> obs;
  kitchen::ObserveOptions opt;
};

void env_init(Env& e, kitchen::TaskId task, int patch);
// The kitchen of `cfg` (a run's: agent::kitchen_config_of; Geometric visibility, the
// projected-bounds test of kitchen/visibility.h, is for `loadkit bench explore` only).
void env_init(Env& e, kitchen::TaskId task, int patch, const kitchen::KitchenConfig& cfg);
void env_reset(Env& e, std::uint64_t seed);
kitchen::StepResult env_step(Env& e, kitchen::Action a);
// Re-renders the observation of the current data (after loading a checkpointed Data).
void env_observe(Env& e);
FrameView env_frame(const Env& e);
// Views into any observation (a trace replay's, agent/policy.cc), as env_frame does.
FrameView observation_frame(const kitchen::Observation& obs);
MemoryLayout env_layout(const Env& e, bool pixels, bool oracle);

}  // namespace agent
