// Loading a checkpoint's agent and recording its traces (see policy.h).
#include "agent/policy.h"

#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

#include "agent/agents.h"
#include "agent/env.h"
#include "agent/run_checkpoint.h"
#include "engine/rng.h"

namespace agent {

std::unique_ptr<CheckpointAgent> load_checkpoint_agent(const std::string& checkpoint) {
  CheckpointLearner c = read_checkpoint_learner(checkpoint);
  auto p = std::make_unique<CheckpointAgent>();
  p->cfg = c.cfg;
  kitchen::parse_task(p->cfg.task, &p->task);
  p->learner = std::move(c.learner);
  p->first_success_step = c.first_success_step;
  return p;
}

kitchen::TraceHeader checkpoint_trace_header(const CheckpointAgent& p, std::uint64_t seed) {
  const kitchen::KitchenConfig kc = kitchen_config_of(p.cfg);  // the training env (agent/run.cc)
  kitchen::TraceHeader h = kitchen::trace_header(p.task, kc, seed);
  h.patch_size = p.cfg.patch;
  h.policy = kitchen::TracePolicy::Checkpoint;
  // producer "AGENT PRESET": what recorded the trace, for people and for diff_traces
  std::snprintf(h.producer, sizeof h.producer, "%s %s", p.cfg.agent.c_str(), p.cfg.preset.c_str());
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

std::vector<ExplainedStep> explain_episode(CheckpointAgent& p, std::uint64_t seed, int max_steps,
                                           float epsilon, const ExplainHook* hook) {
  if (max_steps < 1 || max_steps > 1000000)
    throw std::invalid_argument("steps must be in [1, 1000000]");
  if (!(epsilon >= 0.0f && epsilon <= 1.0f))
    throw std::invalid_argument("epsilon must lie in [0, 1]");
  Env env;
  env_init(env, p.task, p.cfg.patch, kitchen_config_of(p.cfg));
  env_reset(env, seed);
  engine::Rng rng = engine::Rng::from_seed(seed, 0x6578706c61696eull /* "explain" */);
  Learner& L = *p.learner;
  std::vector<float> q(static_cast<std::size_t>(num_actions(L.online.cfg.max_objects)));
  std::vector<ExplainedStep> out;
  for (int t = 0; t < max_steps; ++t) {
    const FrameView f = env_frame(env);
    ExplainedStep e;
    const Choice c = choose(L, f, epsilon, rng, q.data());
    e.visible = c.visible;
    e.greedy = !c.random;
    const int n = num_actions(e.visible), a = c.action;
    for (int k = 0; k < kitchen::kNumNavActions; ++k)
      if (k == 0 || q[k] > e.q_best_nav) e.best_nav = k, e.q_best_nav = q[k];
    for (int k = kitchen::kNumNavActions; k < n; ++k)
      if (e.best_interaction < 0 || q[k] > e.q_best_interaction)
        e.best_interaction = k, e.q_best_interaction = q[k];
    e.action = decode_action(a);
    e.q_action = q[a];
    e.target_id = a < kitchen::kNumNavActions ? -1 : env.obs->ids[e.action.target];
    if (e.target_id >= 0) e.target_type = env.model->objects[e.target_id].type;
    if (hook != nullptr && hook->chose != nullptr) hook->chose(hook->ctx, env, e, q.data());
    const kitchen::StepResult r = env_step(env, e.action);
    e.ok = r.action_ok;
    e.failure = r.failure;
    e.reward = r.reward;
    e.success = r.success;
    if (hook != nullptr && hook->stepped != nullptr) hook->stepped(hook->ctx, env, e);
    out.push_back(e);
    if (r.done) break;
  }
  return out;
}

}  // namespace agent
