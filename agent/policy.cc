// Loading a checkpoint's agent and recording its traces (see policy.h).
#include "agent/policy.h"

#include <cstdio>
#include <stdexcept>
#include <string>

#include "agent/agents.h"
#include "agent/env.h"
#include "agent/serialize.h"
#include "engine/rng.h"

namespace agent {

std::unique_ptr<CheckpointAgent> load_checkpoint_agent(const std::string& checkpoint) {
  Reader r(checkpoint);
  auto p = std::make_unique<CheckpointAgent>();
  p->cfg = read_run_header(r);  // validated: task, agent and preset parse
  AgentSpec spec;
  parse_agent(p->cfg.agent, &spec);
  kitchen::parse_task(p->cfg.task, &p->task);
  nets::ModelConfig net = net_config(p->cfg.preset);
  net.patch = p->cfg.patch;
  p->learner = std::make_unique<Learner>(net, spec, learner_config_for(net), p->cfg.seed);
  learner_load(*p->learner, r);
  r.section_end();
  return p;
}

kitchen::TraceHeader checkpoint_trace_header(const CheckpointAgent& p, std::uint64_t seed) {
  kitchen::KitchenConfig kc;
  kc.visibility = kitchen::Visibility::Rendered;  // the training env (agent/env.cc)
  kitchen::TraceHeader h = kitchen::trace_header(p.task, kc, seed);
  h.patch_size = p.cfg.patch;
  h.policy = kitchen::TracePolicy::Checkpoint;
  std::snprintf(h.agent, sizeof h.agent, "%s", p.cfg.agent.c_str());
  std::snprintf(h.preset, sizeof h.preset, "%s", p.cfg.preset.c_str());
  return h;
}

kitchen::Trace record_checkpoint(CheckpointAgent& p, std::uint64_t seed, int steps, float epsilon) {
  if (steps < 1 || static_cast<std::uint32_t>(steps) > kitchen::kMaxTraceSteps)
    throw std::invalid_argument("steps must be in [1, " + std::to_string(kitchen::kMaxTraceSteps) +
                                "]");
  if (!(epsilon >= 0.0f && epsilon <= 1.0f))
    throw std::invalid_argument("epsilon must lie in [0, 1]");
  const kitchen::TraceHeader h = checkpoint_trace_header(p, seed);
  auto sim = kitchen::make_trace_sim(h);
  kitchen::TraceRecorder rec(h);
  kitchen::sim_reset(*sim, seed);
  rec.begin(sim->d, &sim->obs);
  engine::Rng rng = engine::Rng::from_seed(seed, 0x7265636f7264ull /* "record" */);
  std::uint64_t episode_seeds = seed;
  for (int k = 0; k < steps; ++k) {
    std::uint8_t flags = 0;
    std::uint64_t reset_seed = 0;
    if (sim->d.done) {
      reset_seed = engine::splitmix64(episode_seeds);
      kitchen::sim_reset(*sim, reset_seed);
      flags = kitchen::kStepReset;
    }
    const kitchen::Action a =
        decode_action(act(*p.learner, observation_frame(sim->obs), epsilon, rng));
    kitchen::sim_step(*sim, a);
    rec.add(sim->d, &sim->obs, a, flags, reset_seed);
  }
  return std::move(rec.trace());
}

}  // namespace agent
