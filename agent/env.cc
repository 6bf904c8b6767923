#include "agent/env.h"

#include "kitchen/step.h"

namespace agent {

void env_init(Env& e, kitchen::TaskId task, int patch) {
  kitchen::KitchenConfig kc;
  kc.visibility = kitchen::Visibility::Rendered;
  env_init(e, task, patch, kc);
}

void env_init(Env& e, kitchen::TaskId task, int patch, const kitchen::KitchenConfig& cfg) {
  e.model = std::make_unique<kitchen::Model>(kitchen::build_model(task, cfg));
  e.data = std::make_unique<kitchen::Data>();
  e.renderer = std::make_unique<kitchen::Renderer>();
  kitchen::renderer_init(*e.renderer, *e.model);
  e.obs = std::make_unique<kitchen::Observation>();
  e.opt.patch_size = patch;
}

void env_observe(Env& e) {
  kitchen::observe(*e.model, *e.data, *e.renderer, *e.obs, e.opt);
}

void env_reset(Env& e, std::uint64_t seed) {
  kitchen::reset(*e.model, *e.data, seed);
  env_observe(e);
}

kitchen::StepResult env_step(Env& e, kitchen::Action a) {
  const kitchen::StepResult r = kitchen::step(*e.model, *e.data, a);
  env_observe(e);
  return r;
}

FrameView observation_frame(const kitchen::Observation& obs) {
  FrameView f;
  f.ego = obs.ego;
  f.loc = obs.loc;
  f.count = obs.num_visible;
  f.patches = &obs.patches[0][0];
  f.patch_stride = static_cast<int>(sizeof obs.patches[0]);
  f.oracle = &obs.oracle[0][0];
  f.oracle_stride = static_cast<int>(sizeof obs.oracle[0]);
  return f;
}

FrameView env_frame(const Env& e) {
  return observation_frame(*e.obs);
}

MemoryLayout env_layout(const Env& e, bool pixels, bool oracle) {
  MemoryLayout l;
  l.ego_bytes = kitchen::kEgoSize * kitchen::kEgoSize;
  l.patch_bytes = pixels ? e.opt.patch_size * e.opt.patch_size : 0;
  l.oracle = oracle;
  l.max_objects = kitchen::kMaxVisible;
  return l;
}

}  // namespace agent
