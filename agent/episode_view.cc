// Building episode views from traces, logged episodes and checkpoint episodes (see
// episode_view.h). Not a hot path: it renders, encodes and builds strings per step.
#include "agent/episode_view.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "agent/env.h"
#include "agent/epsilon.h"
#include "agent/learner.h"
#include "engine/fingerprint.h"
#include "engine/hash.h"
#include "kitchen/render.h"
#include "kitchen/step.h"
#include "nets/object_model.h"

namespace agent {

int ViewImages::add(const std::uint8_t* pixels, int width, int height, int channels) {
  const std::size_t n = static_cast<std::size_t>(width) * height * channels;
  engine::Hasher h;
  h.add_pod(width);
  h.add_pod(height);
  h.add_pod(channels);
  h.add(pixels, n);
  const std::uint64_t key = h.finish();
  const auto it = index_.find(key);
  if (it != index_.end()) return it->second;
  encoded_.push_back(encode_(pixels, width, height, channels));
  bytes_ += encoded_.back().size();
  const int id = static_cast<int>(encoded_.size()) - 1;
  index_.emplace(key, id);
  return id;
}

namespace {

// The pieces of a running kitchen a view reads (a TraceSim's or an Env's).
struct SimView {
  const kitchen::Model& model;
  const kitchen::Data& d;
  kitchen::Renderer& renderer;
  const kitchen::Observation& obs;
};

struct Capture {
  ViewImages& images;
  std::vector<std::uint8_t> rgb =
      std::vector<std::uint8_t>(3 * kitchen::kImageSize * kitchen::kImageSize);
  int last_after = -1;  // frame after the previous step (the next step's frame)
};

int render_frame(Capture& c, const SimView& s) {
  kitchen::render(s.model, s.d, s.renderer, c.rgb.data());
  return c.images.add(c.rgb.data(), kitchen::kImageSize, kitchen::kImageSize, 3);
}

// The frame acted on: RGB frame, ego frame, each visible object's box, label and patch.
void capture_before(Capture& c, const SimView& s, bool reset, ViewStep& out) {
  out.frame = reset || c.last_after < 0 ? render_frame(c, s) : c.last_after;
  out.ego = c.images.add(s.obs.ego, kitchen::kEgoSize, kitchen::kEgoSize, 1);
  const int p = s.obs.patch_size;
  for (int k = 0; k < s.obs.num_visible; ++k) {
    ViewObject o;
    o.label = kitchen::object_label(s.model, s.obs.ids[k]);
    o.box = s.obs.box[k];
    o.patch = c.images.add(s.obs.patch(k), p, p, 1);
    out.objects.push_back(std::move(o));
  }
}

std::string target_label(const kitchen::Model& m, const kitchen::Data& before, kitchen::Action a) {
  if (kitchen::is_navigation(a.type)) return "";
  if (a.target >= before.visible.size()) return "(no object " + std::to_string(a.target) + ")";
  return kitchen::object_label(m, before.visible[a.target]);
}

std::string step_hash(const kitchen::Data& d, std::uint64_t obs_hash, kitchen::Action a, bool reset,
                      std::uint64_t reset_seed) {
  return "a" + std::to_string(a.type) + "." + std::to_string(a.target) +
         (reset ? " r" + std::to_string(reset_seed) : "") + " d" + engine::hex64(kitchen::hash(d)) +
         " o" + engine::hex64(obs_hash);
}

// Action index a of a frame with these object ids, in words ("Pickup Bread_1").
std::string action_words(const kitchen::Model& m, const kitchen::Observation& obs, int a) {
  const kitchen::Action act = decode_action(a);
  std::string s = kitchen::action_type_name(act.type);
  if (!kitchen::is_navigation(act.type) && act.target < obs.num_visible)
    s += " " + kitchen::object_label(m, obs.ids[act.target]);
  return s;
}

// ---- the network's outputs on a frame ----
struct NetProbe {
  Learner* L = nullptr;
  std::vector<float> q, z, attn, z_next, pred;
  int chosen = -1, interaction = -1;  // the pending object-model prediction
};

void probe_init(NetProbe& p, Learner& L) {
  p.L = &L;
  const std::size_t N = static_cast<std::size_t>(L.online.cfg.max_objects), d = L.online.d_o;
  p.q.resize(static_cast<std::size_t>(num_actions(static_cast<int>(N))));
  p.z.resize(N * d);
  p.attn.resize(N * d);
  p.z_next.resize(N * d);
  p.pred.resize(N * d);
}

// After a forward pass on the frame acted on (the tape holds it; p.q its Q values).
void probe_choice(NetProbe& p, const SimView& s, int action, float epsilon, int random,
                  ViewStep& out) {
  Learner& L = *p.L;
  const int N = L.online.cfg.max_objects, n = std::min(s.obs.num_visible, N);
  const int na = num_actions(n);
  ViewNet& net = out.net;
  net.present = true;
  net.epsilon = epsilon;
  net.random = random;
  net.q_action = p.q[static_cast<std::size_t>(action)];
  int best = 0;
  std::vector<int> order(static_cast<std::size_t>(na));
  for (int a = 0; a < na; ++a) {
    order[static_cast<std::size_t>(a)] = a;
    if (p.q[static_cast<std::size_t>(a)] > p.q[static_cast<std::size_t>(best)]) best = a;
  }
  net.greedy = action == best;
  std::stable_sort(order.begin(), order.end(), [&p](int a, int b) {
    return p.q[static_cast<std::size_t>(a)] > p.q[static_cast<std::size_t>(b)];
  });
  bool nav = false;
  for (int k = 0; k < na && k < kTopQ; ++k) {
    const int a = order[static_cast<std::size_t>(k)];
    nav |= a < kitchen::kNumNavActions;
    net.top.push_back({action_words(s.model, s.obs, a), p.q[static_cast<std::size_t>(a)]});
  }
  // the best navigation action too, when interactions fill the list
  for (int k = 0; !nav && k < na; ++k) {
    const int a = order[static_cast<std::size_t>(k)];
    if (a >= kitchen::kNumNavActions) continue;
    net.top.push_back({action_words(s.model, s.obs, a), p.q[static_cast<std::size_t>(a)]});
    nav = true;
  }
  const nets::Tape& t = L.online.tape;
  if (L.online.cfg.variant == nets::Variant::kAttention && t.p2 != nullptr) {
    net.attention = true;
    for (int k = 0; k < n && k < static_cast<int>(out.objects.size()); ++k)
      out.objects[static_cast<std::size_t>(k)].attention = t.p2[k];
  }
  p.chosen = -1;
  const kitchen::Action act = decode_action(action);
  if (L.head == nullptr || kitchen::is_navigation(act.type) || act.target >= n) return;
  const std::size_t floats = static_cast<std::size_t>(N) * L.online.d_o;
  std::memcpy(p.z.data(), nets::z_objects(L.online), sizeof(float) * floats);
  if (L.head->cfg.attention)
    std::memcpy(p.attn.data(), nets::attention_objects(L.online), sizeof(float) * floats);
  p.chosen = act.target;
  p.interaction = act.type - kitchen::kNumNavActions;
}

double cosine(const float* a, const float* b, int d) {
  double ab = 0, aa = 0, bb = 0;
  for (int t = 0; t < d; ++t) {
    ab += static_cast<double>(a[t]) * b[t];
    aa += static_cast<double>(a[t]) * a[t];
    bb += static_cast<double>(b[t]) * b[t];
  }
  return ab / (std::sqrt(aa) * std::sqrt(bb) + 1e-12);
}

// After the step: the object model's predictions against the objects seen next.
void probe_next(NetProbe& p, const kitchen::Observation& next, ViewStep& out) {
  if (p.L == nullptr || p.chosen < 0) return;
  Learner& L = *p.L;
  const int N = L.online.cfg.max_objects, d = L.online.d_o;
  const float* mask = L.s.mask;  // row 0: the frame acted on (staged by its forward pass)
  nets::object_model_predict(*L.head, p.z.data(), p.attn.data(), mask, p.chosen, p.interaction,
                             p.pred.data());
  stage_frame(L, observation_frame(next), L.s2, 0);
  nets::encode_objects(L.online, L.s2.objects, L.s2.mask, 1, p.z_next.data());
  out.net.similarity = true;
  for (int i = 0; i < N && i < static_cast<int>(out.objects.size()); ++i) {
    if (mask[i] == 0.0f) continue;
    const float* zi = p.z.data() + static_cast<std::size_t>(i) * d;
    const float* pi = p.pred.data() + static_cast<std::size_t>(i) * d;
    const int label = nets::next_step_label(zi, p.z_next.data(), L.s2.mask, N, d);
    if (label < 0) continue;
    ViewObject& o = out.objects[static_cast<std::size_t>(i)];
    o.similarity =
        static_cast<float>(cosine(pi, p.z_next.data() + static_cast<std::size_t>(label) * d, d));
    o.predicted_label = nets::next_step_label(pi, p.z_next.data(), L.s2.mask, N, d) == label;
  }
}

void fill_outcome(const kitchen::StepResult& r, ViewStep& s) {
  s.ok = r.action_ok;
  s.failure = r.action_ok ? "" : kitchen::failure_name(r.failure);
  s.reward = r.reward;
  s.success = r.success;
  s.done = r.done;
}

// One action to re-execute; want_hash 0: not checked.
struct StepInput {
  kitchen::Action action;
  bool reset = false;
  std::uint64_t reset_seed = 0, want_hash = 0;
};

// The observation of the current state when the source did not observe (geometric traces
// recorded without observe): rendered from a copy, so the replayed Data stays as recorded.
void ensure_observation(kitchen::TraceSim& sim) {
  if (sim.header.observe) return;
  if (sim.renderer.model != &sim.model) kitchen::renderer_init(sim.renderer, sim.model);
  kitchen::Data copy = sim.d;
  kitchen::ObserveOptions opt;
  opt.patch_size = sim.header.patch_size;
  kitchen::observe(sim.model, copy, sim.renderer, sim.obs, opt);
}

ViewRun view_inputs(ViewImages& images, const kitchen::TraceHeader& h, std::uint64_t seed,
                    const std::vector<StepInput>& inputs, CheckpointAgent* agent,
                    float (*epsilon_of)(const void*, int), const void* eps_ctx,
                    const ViewRange& range) {
  ViewRun run;
  run.task = kitchen::task_slug(h.task);
  run.step_penalty = h.cfg.step_penalty;
  run.total_steps = static_cast<int>(inputs.size());
  auto sim = kitchen::make_trace_sim(h);
  kitchen::sim_reset(*sim, seed);
  ensure_observation(*sim);
  run.initial_hash = "d" + engine::hex64(kitchen::hash(sim->d)) + " o" +
                     engine::hex64(kitchen::sim_obs_hash(*sim));
  Capture cap{images};
  NetProbe probe;
  if (agent != nullptr) probe_init(probe, *agent->learner);
  auto before = std::make_unique<kitchen::Data>();
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const StepInput& in = inputs[k];
    const int step = static_cast<int>(k) + 1;
    if (in.reset) {
      kitchen::sim_reset(*sim, in.reset_seed);
      ensure_observation(*sim);
    }
    const bool keep = range.keeps(step);
    *before = sim->d;
    ViewStep s;
    const SimView view{sim->model, sim->d, sim->renderer, sim->obs};
    if (keep) {
      s.step = step;
      s.reset = in.reset;
      s.action = kitchen::action_type_name(in.action.type);
      s.target = target_label(sim->model, *before, in.action);
      capture_before(cap, view, in.reset, s);
      if (agent != nullptr) {
        q_values(*agent->learner, observation_frame(sim->obs), probe.q.data());
        probe_choice(probe, view, encode_action(in.action), epsilon_of(eps_ctx, step), -1, s);
      }
    }
    const kitchen::StepResult r = kitchen::sim_step(*sim, in.action);
    ensure_observation(*sim);
    if (in.want_hash != 0 && kitchen::hash(sim->d) != in.want_hash)
      throw std::runtime_error("step " + std::to_string(step) +
                               " does not replay in this build (see loadkit replay)");
    if (!keep) {
      cap.last_after = -1;
      continue;
    }
    fill_outcome(r, s);
    s.changes = kitchen::state_changes(sim->model, *before, sim->d);
    s.frame_after = cap.last_after = render_frame(cap, view);
    probe_next(probe, sim->obs, s);
    s.hash = step_hash(sim->d, kitchen::sim_obs_hash(*sim), in.action, in.reset, in.reset_seed);
    run.steps.push_back(std::move(s));
  }
  return run;
}

float no_epsilon(const void*, int) {
  return 0.0f;
}

struct LoggedEpsilon {
  const TrainConfig* cfg;
  const LoggedEpisode* e;
  std::uint64_t first_success_step;  // the checkpoint's (a schedule from the first success)
};
// Evaluation episodes act with the evaluation epsilon; a training episode's step k ran at
// training step e.step - n + k (e.step: where it ended), on the run's schedule.
float logged_epsilon(const void* ctx, int step) {
  const auto* c = static_cast<const LoggedEpsilon*>(ctx);
  if (c->e->kind == EpisodeKind::Evaluation) return c->cfg->eval_epsilon;
  const std::uint64_t n = c->e->actions.size();
  const std::uint64_t at = c->e->step + static_cast<std::uint64_t>(step) >= n
                               ? c->e->step + static_cast<std::uint64_t>(step) - n
                               : 0;
  return epsilon_since(c->cfg->epsilon, at, c->cfg->steps, c->cfg->epsilon_from_first_success,
                       c->first_success_step);
}

}  // namespace

ViewRun view_trace(ViewImages& images, const kitchen::Trace& t, const ViewRange& range) {
  std::vector<StepInput> in(t.steps.size());
  for (std::size_t k = 0; k < t.steps.size(); ++k) {
    const kitchen::TraceStep& s = t.steps[k];
    in[k].action = s.action;
    in[k].reset = (s.flags & kitchen::kStepReset) != 0;
    in[k].reset_seed = s.reset_seed;
    in[k].want_hash = s.data_hash;
  }
  ViewRun run =
      view_inputs(images, t.header, t.header.seed, in, nullptr, no_epsilon, nullptr, range);
  run.title = std::string(kitchen::task_slug(t.header.task)) + " seed " +
              std::to_string(t.header.seed) + ", " + kitchen::trace_policy_name(t.header.policy) +
              " policy" +
              (t.header.producer[0] != '\0' ? std::string(" ") + t.header.producer : "");
  return run;
}

ViewRun view_logged_episode(ViewImages& images, const EpisodeLogHeader& log_header,
                            const LoggedEpisode& e, CheckpointAgent* agent,
                            const ViewRange& range) {
  const kitchen::TraceHeader& h = log_header.kitchen;
  if (agent != nullptr && agent->task != h.task)
    throw std::runtime_error("the checkpoint's task differs from the episode log's");
  std::vector<StepInput> in(e.actions.size());
  for (std::size_t k = 0; k < e.actions.size(); ++k) in[k].action = e.actions[k];
  if (!in.empty()) in.back().want_hash = e.final_hash;  // the log keeps the final state only
  const TrainConfig cfg = agent != nullptr ? agent->cfg : TrainConfig{};
  const LoggedEpsilon eps{&cfg, &e, agent != nullptr ? agent->first_success_step : 0};
  ViewRun run = view_inputs(images, h, e.seed, in, agent, logged_epsilon, &eps, range);
  run.title = std::string(kitchen::task_slug(h.task)) + " " + episode_kind_name(e.kind) +
              " episode " + std::to_string(e.index) + " (step " + std::to_string(e.step) +
              ", seed " + std::to_string(e.seed) + ")";
  return run;
}

namespace {
struct PlayCapture {
  Capture cap;
  NetProbe probe;
  const ViewRange* range;
  float epsilon;
  ViewRun* run;
  std::unique_ptr<kitchen::Data> before = std::make_unique<kitchen::Data>();
  ViewStep s{};
  int step = 0;
};

void play_chose(void* ctx, const Env& env, const ExplainedStep& e, const float* q) {
  auto* c = static_cast<PlayCapture*>(ctx);
  ++c->step;
  if (c->step == 1)
    c->run->initial_hash = "d" + engine::hex64(kitchen::hash(*env.data)) + " o" +
                           engine::hex64(kitchen::observation_hash(*env.obs));
  if (!c->range->keeps(c->step)) return;
  *c->before = *env.data;
  c->s = ViewStep{};
  c->s.step = c->step;
  c->s.action = kitchen::action_type_name(e.action.type);
  c->s.target = target_label(*env.model, *env.data, e.action);
  const SimView view{*env.model, *env.data, *env.renderer, *env.obs};
  capture_before(c->cap, view, false, c->s);
  const int n = num_actions(std::min(env.obs->num_visible, c->probe.L->online.cfg.max_objects));
  std::copy(q, q + n, c->probe.q.begin());
  probe_choice(c->probe, view, encode_action(e.action), c->epsilon, e.greedy ? 0 : 1, c->s);
}

void play_stepped(void* ctx, const Env& env, const ExplainedStep& e) {
  auto* c = static_cast<PlayCapture*>(ctx);
  if (!c->range->keeps(c->step)) {
    c->cap.last_after = -1;
    return;
  }
  ViewStep& s = c->s;
  s.ok = e.ok;
  s.failure = e.ok ? "" : kitchen::failure_name(e.failure);
  s.reward = e.reward;
  s.success = e.success;
  s.done = env.data->done != 0;
  s.changes = kitchen::state_changes(*env.model, *c->before, *env.data);
  const SimView view{*env.model, *env.data, *env.renderer, *env.obs};
  s.frame_after = c->cap.last_after = render_frame(c->cap, view);
  probe_next(c->probe, *env.obs, s);
  s.hash = step_hash(*env.data, kitchen::observation_hash(*env.obs), e.action, false, 0);
  c->run->steps.push_back(std::move(s));
}
}  // namespace

ViewRun view_checkpoint_episode(ViewImages& images, CheckpointAgent& agent, std::uint64_t seed,
                                int max_steps, float epsilon, const ViewRange& range) {
  ViewRun run;
  run.task = kitchen::task_slug(agent.task);
  run.step_penalty = checkpoint_trace_header(agent, seed).cfg.step_penalty;
  PlayCapture c{Capture{images}, NetProbe{}, &range, epsilon, &run};
  probe_init(c.probe, *agent.learner);
  const ExplainHook hook{play_chose, play_stepped, &c};
  const std::vector<ExplainedStep> steps = explain_episode(agent, seed, max_steps, epsilon, &hook);
  run.total_steps = static_cast<int>(steps.size());
  run.title = run.task + " seed " + std::to_string(seed) + ", " + agent.cfg.agent +
              " checkpoint (" + agent.cfg.preset + ", epsilon " +
              std::to_string(epsilon).substr(0, 4) + ")";
  return run;
}

}  // namespace agent
