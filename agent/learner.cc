#include "agent/learner.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "engine/hash.h"
#include "kitchen/observation_contract.h"

namespace agent {

namespace {

[[noreturn]] void mismatch(const char* field, int net, const char* what, int expected) {
  throw std::invalid_argument(std::string("network ") + field + " " + std::to_string(net) +
                              " disagrees with the observation's " + what + " " +
                              std::to_string(expected));
}

// The network a Learner builds: checked against the observation contract first.
nets::ModelConfig configured(nets::ModelConfig net, const AgentSpec& spec, int batch) {
  check_network_inputs(net);
  apply(spec, net);
  net.max_batch = batch;
  return net;
}

void alloc_batch(arena::Arena& mem, StagedBatch& b, int B, int N, int ego, int objf) {
  b.ego = LK_ALLOC_ZEROED(mem, float, static_cast<std::size_t>(B) * ego);
  b.loc = LK_ALLOC_ZEROED(mem, float, static_cast<std::size_t>(B) * kLocFloats);
  b.objects = LK_ALLOC_ZEROED(mem, float, static_cast<std::size_t>(B) * N * objf);
  b.mask = LK_ALLOC_ZEROED(mem, float, static_cast<std::size_t>(B) * N);
  b.count = LK_ALLOC_ZEROED(mem, int, B);
}

nets::Batch as_batch(const Learner& L, const StagedBatch& s, int B) {
  nets::Batch in;
  in.ego = s.ego;
  in.loc = s.loc;
  if (L.online.cfg.objects == nets::ObjectInput::kPixels)
    in.patches = s.objects;
  else
    in.oracle = s.objects;
  in.mask = s.mask;
  in.B = B;
  return in;
}

// Masked argmax over row b of the Q outputs; ties go to the lowest action index.
int argmax_row(const nets::QOut& q, int b, int N, int count, float* best) {
  const int nI = kitchen::kNumInteractions, nN = kitchen::kNumNavActions;
  int arg = 0;
  float m = q.q_nav[b * nN];
  for (int j = 1; j < nN; ++j)
    if (q.q_nav[b * nN + j] > m) m = q.q_nav[b * nN + j], arg = j;
  for (int k = 0; k < count; ++k)
    for (int j = 0; j < nI; ++j) {
      const float v = q.q_int[(b * N + k) * nI + j];
      if (v > m) m = v, arg = nN + k * nI + j;
    }
  if (best != nullptr) *best = m;
  return arg;
}

float q_at(const nets::QOut& q, int b, int N, int a) {
  const int nI = kitchen::kNumInteractions, nN = kitchen::kNumNavActions;
  if (a < nN) return q.q_nav[b * nN + a];
  return q.q_int[(b * N + (a - nN) / nI) * nI + (a - nN) % nI];
}

}  // namespace

LearnerConfig learner_config_for(const nets::ModelConfig& net) {
  LearnerConfig c;
  // the object model scales with the preset: the paper's d_a = 64 and hidden 256 for the
  // paper preset; half of both for compact (its Q heads are 128 wide)
  c.model.d_a = net.q_hidden >= 256 ? 64 : 32;
  c.model.hidden = net.q_hidden;
  if (net.q_hidden < 256) {  // compact / tiny: half the decoder widths of the paper's table
    c.cobra.c0 = c.cobra.c1 = 32;
    c.cobra.c2 = 16;
    c.cobra.d_a = c.model.d_a;
    c.cobra.hidden = c.model.hidden;
  }
  if (net.q_hidden <= 32) {  // the test preset: the smallest decoder that has every layer
    c.cobra.c0 = c.cobra.c1 = c.cobra.c2 = 4;
    c.model.d_a = c.cobra.d_a = 8;
  }
  return c;
}

void set_td_target_bounds(LearnerConfig& c, float step_penalty, float success_reward) {
  c.target_max = success_reward - step_penalty;
  c.target_min = -step_penalty / (1.0f - c.gamma);
}

void check_network_inputs(const nets::ModelConfig& net) {
  if (net.loc_in != kLocFloats) mismatch("loc_in", net.loc_in, "location floats", kLocFloats);
  if (net.oracle_features != kOracleFloats)
    mismatch("oracle_features", net.oracle_features, "oracle features", kOracleFloats);
  if (net.oracle_categories < kitchen::kObjectCategories)
    mismatch("oracle_categories", net.oracle_categories, "object categories",
             kitchen::kObjectCategories);
}

void check_observation_contract(const nets::ModelConfig& net, const MemoryLayout& frames) {
  check_network_inputs(net);
  if (net.ego_size * net.ego_size != frames.ego_bytes)
    mismatch("ego_size^2", net.ego_size * net.ego_size, "ego bytes", frames.ego_bytes);
  if (net.max_objects != frames.max_objects)
    mismatch("max_objects", net.max_objects, "object slots", frames.max_objects);
  if (net.objects == nets::ObjectInput::kPixels && net.patch * net.patch != frames.patch_bytes)
    mismatch("patch^2", net.patch * net.patch, "patch bytes", frames.patch_bytes);
  if (net.objects != nets::ObjectInput::kPixels && !frames.oracle)
    throw std::invalid_argument("network reads oracle features the frames do not store");
}

Learner::Learner(const nets::ModelConfig& net, const AgentSpec& sp, const LearnerConfig& c,
                 std::uint64_t seed)
    : spec(sp),
      cfg(c),
      online(configured(net, sp, c.batch), seed),
      target(configured(net, sp, c.batch), seed) {
  for (const nets::Linear* out : {&online.q_int_fc[2], &online.q_nav_fc[2]}) {
    float* b = nets::value(online.params, out->b);
    for (int i = 0; i < out->out; ++i) b[i] += cfg.q_init;
  }
  nets::copy_values(target.params, online.params);
  rng = engine::Rng::from_seed(seed, 0x6c6561726eull /* "learn" */);
  const int B = cfg.batch, N = online.cfg.max_objects, d_o = online.d_o;
  const int ego = online.cfg.ego_size * online.cfg.ego_size;
  obj_floats = online.obj_in_floats;
  if (sp.aux == Aux::kCobra) cobra = std::make_unique<nets::CobraHead>(online, cfg.cobra, seed);
  if (sp.aux == Aux::kObjectModel) {
    nets::ObjectModelConfig mc = cfg.model;
    mc.attention = sp.model_attention;
    head = std::make_unique<nets::ObjectModel>(online, mc, seed);
  }
  const std::size_t BN = static_cast<std::size_t>(B) * N;
  const std::size_t floats = 2 * (B * (ego + kLocFloats + 1) + BN * (obj_floats + 1)) +
                             BN * kitchen::kNumInteractions + B * kitchen::kNumNavActions + 3 * B +
                             3 * BN * d_o;
  mem.init(floats * sizeof(float) + 20 * B + 64 * arena::kAlign, "learner");
  alloc_batch(mem, s, B, N, ego, obj_floats);
  alloc_batch(mem, s2, B, N, ego, obj_floats);
  dq_int = LK_ALLOC_ZEROED(mem, float, BN* kitchen::kNumInteractions);
  dq_nav = LK_ALLOC_ZEROED(mem, float, static_cast<std::size_t>(B) * kitchen::kNumNavActions);
  y = LK_ALLOC_ZEROED(mem, float, B);
  rew = LK_ALLOC_ZEROED(mem, float, B);
  bound = LK_ALLOC_ZEROED(mem, float, B);
  term = LK_ALLOC_ZEROED(mem, std::uint8_t, B);
  z_next = LK_ALLOC_ZEROED(mem, float, BN* d_o);
  dz = LK_ALLOC_ZEROED(mem, float, BN* d_o);
  dattn = LK_ALLOC_ZEROED(mem, float, BN* d_o);
  type = LK_ALLOC_ZEROED(mem, std::uint8_t, B);
  tgt = LK_ALLOC_ZEROED(mem, std::uint8_t, B);
  best_next = LK_ALLOC_ZEROED(mem, int, B);
  chosen = LK_ALLOC_ZEROED(mem, int, B);
  int_action = LK_ALLOC_ZEROED(mem, int, B);
}

kitchen::Action decode_action(int a) {
  const int nN = kitchen::kNumNavActions, nI = kitchen::kNumInteractions;
  if (a < nN) return {static_cast<std::uint8_t>(a), 0};
  return {static_cast<std::uint8_t>(nN + (a - nN) % nI), static_cast<std::uint8_t>((a - nN) / nI)};
}

int encode_action(kitchen::Action a) {
  const int nN = kitchen::kNumNavActions, nI = kitchen::kNumInteractions;
  if (a.type < nN) return a.type;
  return nN + a.target * nI + (a.type - nN);
}

int random_action(RandomDraw draw, int visible, engine::Rng& rng) {
  const int nN = kitchen::kNumNavActions, nI = kitchen::kNumInteractions;
  if (draw == RandomDraw::kUniform)
    return static_cast<int>(rng.below(static_cast<std::uint32_t>(num_actions(visible))));
  const int type =
      static_cast<int>(rng.below(static_cast<std::uint32_t>(visible > 0 ? nN + nI : nN)));
  if (type < nN) return type;
  const int target = static_cast<int>(rng.below(static_cast<std::uint32_t>(visible)));
  return encode_action({static_cast<std::uint8_t>(type), static_cast<std::uint8_t>(target)});
}

void stage_frame(const Learner& L, const FrameView& f, StagedBatch& out, int b) {
  const int N = L.online.cfg.max_objects, ego = L.online.cfg.ego_size * L.online.cfg.ego_size;
  const int of = L.obj_floats;
  constexpr float k255 = 1.0f / 255.0f;
  float* e = out.ego + static_cast<std::size_t>(b) * ego;
  for (int i = 0; i < ego; ++i) e[i] = static_cast<float>(f.ego[i]) * k255;
  std::memcpy(out.loc + b * kLocFloats, f.loc, sizeof(float) * kLocFloats);
  const int n = f.count < N ? f.count : N;
  // rows at or past a row's count are zero (allocated zeroed, cleared when the count drops),
  // so only the slots the previous frame used need clearing
  const int prev = out.count[b];
  out.count[b] = n;
  float* o = out.objects + static_cast<std::size_t>(b) * N * of;
  const bool pixels = L.online.cfg.objects == nets::ObjectInput::kPixels;
  for (int k = 0; k < N; ++k) {
    float* row = o + static_cast<std::size_t>(k) * of;
    out.mask[b * N + k] = k < n ? 1.0f : 0.0f;
    if (k >= n) {
      if (k < prev) std::memset(row, 0, sizeof(float) * of);
    } else if (pixels) {
      const std::uint8_t* p = f.patches + static_cast<std::size_t>(k) * f.patch_stride;
      for (int i = 0; i < of; ++i) row[i] = static_cast<float>(p[i]) * k255;
    } else {
      std::memcpy(row,
                  reinterpret_cast<const std::uint8_t*>(f.oracle) +
                      static_cast<std::size_t>(k) * f.oracle_stride,
                  sizeof(float) * of);
    }
  }
}

namespace {

// Forward pass on one frame: the masked argmax, and the Q values in action order when q.
int forward_frame(Learner& L, const FrameView& f, float* q) {
  stage_frame(L, f, L.s, 0);
  const nets::QOut out = nets::forward(L.online, as_batch(L, L.s, 1));
  const int N = L.online.cfg.max_objects, n = L.s.count[0];
  if (q != nullptr)
    for (int a = 0; a < num_actions(n); ++a) q[a] = q_at(out, 0, N, a);
  return argmax_row(out, 0, N, n, nullptr);
}

}  // namespace

int greedy_action(Learner& L, const FrameView& f) {
  return forward_frame(L, f, nullptr);
}

int q_values(Learner& L, const FrameView& f, float* q) {
  forward_frame(L, f, q);
  return L.s.count[0];
}

Choice choose(Learner& L, const FrameView& f, float epsilon, engine::Rng& rng, float* q) {
  Choice c;
  c.visible = f.count < L.online.cfg.max_objects ? f.count : L.online.cfg.max_objects;
  const int greedy = q != nullptr ? forward_frame(L, f, q) : -1;
  if (rng.uniform01f() < epsilon) {
    c.action = random_action(RandomDraw::kUniform, c.visible, rng);
    c.random = true;
  } else {
    c.action = greedy >= 0 ? greedy : forward_frame(L, f, nullptr);
  }
  return c;
}

UpdateStats update(Learner& L, const ExperienceMemory& main, const ExperienceMemory& sil) {
  const int B = L.cfg.batch, N = L.online.cfg.max_objects;
  UpdateStats st;
  if (main.valid + sil.valid == 0)
    throw std::logic_error("update: the replay and SIL buffers are empty");

  // sample: each row from the SIL buffer with probability 1/8 (7:1), when it has data
  for (int b = 0; b < B; ++b) {
    const bool use_sil =
        sil.valid > 0 && (main.valid == 0 || L.rng.uniform01f() < L.cfg.sil_fraction);
    const ExperienceMemory& r = use_sil ? sil : main;
    std::uint64_t seq = 0;
    memory_sample(r, L.rng, &seq);
    st.from_sil += use_sil ? 1 : 0;
    const std::uint32_t k = slot(r, seq);
    stage_frame(L, memory_frame(r, seq), L.s, b);
    stage_frame(L, memory_frame(r, seq + 1), L.s2, b);
    L.type[b] = r.act_type[k];
    L.tgt[b] = r.act_target[k];
    L.rew[b] = r.reward[k];
    L.term[b] = (r.flags[k] & kTerminal) ? 1 : 0;
    L.bound[b] = -std::numeric_limits<float>::infinity();
    if (use_sil && L.cfg.sil_return_bound)
      memory_return_to_success(r, seq, L.cfg.gamma, &L.bound[b]);
  }

  // Double DQN target: a* = argmax_a Q(s', a; online), y = r + gamma Q(s', a*; target).
  // The online and the target pass over s' do not depend on each other (each model has its
  // own tape and scratch), so with a pool they run side by side, one thread each; the
  // layers' own splits then run inline. Each pass is the same serial sequence of operations
  // either way, so the bits do not depend on the thread count.
  nets::QOut q_next, qt;
  const nets::Batch next = as_batch(L, L.s2, B);
  nets::parallel_for(L.online.pool, 2, [&](int t, int) {
    if (t == 0)
      q_next = nets::forward(L.online, next);
    else
      qt = nets::forward(L.target, next);
  });
  for (int b = 0; b < B; ++b) L.best_next[b] = argmax_row(q_next, b, N, L.s2.count[b], nullptr);
  if (L.spec.aux != Aux::kNone)
    std::memcpy(L.z_next, nets::z_objects(L.online),
                sizeof(float) * static_cast<std::size_t>(B) * N * L.online.d_o);
  {
    for (int b = 0; b < B; ++b) {
      // success is terminal (no bootstrap); time-limit truncation is not
      L.y[b] = L.term[b] ? L.rew[b] : L.rew[b] + L.cfg.gamma * q_at(qt, b, N, L.best_next[b]);
      // no return lies outside the bounds, so a target there is the target net's error
      // (a NaN compares false and is left for the loss to show)
      if (L.y[b] > L.cfg.target_max) {
        L.y[b] = L.cfg.target_max;
        ++st.target_clamps;
      } else if (L.y[b] < L.cfg.target_min) {
        L.y[b] = L.cfg.target_min;
        ++st.target_clamps;
      }
      if (L.bound[b] > L.y[b]) {
        L.y[b] = L.bound[b];
        ++st.bound_lifts;
      }
    }
  }

  // TD loss on Q(s, a): mean over the batch of (Q - y)^2
  const nets::QOut q = nets::forward(L.online, as_batch(L, L.s, B));
  std::memset(L.dq_int, 0,
              sizeof(float) * static_cast<std::size_t>(B) * N * kitchen::kNumInteractions);
  std::memset(L.dq_nav, 0, sizeof(float) * static_cast<std::size_t>(B) * kitchen::kNumNavActions);
  double loss = 0.0, qsum = 0.0;
  for (int b = 0; b < B; ++b) {
    const int a = encode_action({L.type[b], L.tgt[b]});
    const float qa = q_at(q, b, N, a);
    const float diff = qa - L.y[b];
    loss += static_cast<double>(diff) * diff;
    qsum += qa;
    const float g = 2.0f * diff / static_cast<float>(B);
    if (a < kitchen::kNumNavActions)
      L.dq_nav[b * kitchen::kNumNavActions + a] = g;
    else
      L.dq_int[(b * N + (a - kitchen::kNumNavActions) / kitchen::kNumInteractions) *
                   kitchen::kNumInteractions +
               (a - kitchen::kNumNavActions) % kitchen::kNumInteractions] = g;
  }
  st.td_loss = static_cast<float>(loss / B);
  st.q_mean = static_cast<float>(qsum / B);

  nets::zero_grad(L.online.params);
  nets::ExtraGrads extra;
  const nets::ExtraGrads* ex = nullptr;
  if (L.spec.aux != Aux::kNone) {
    const std::size_t n = static_cast<std::size_t>(B) * N * L.online.d_o;
    std::memset(L.dz, 0, sizeof(float) * n);
    std::memset(L.dattn, 0, sizeof(float) * n);
    const int nN = kitchen::kNumNavActions;
    for (int b = 0; b < B; ++b) {
      const bool nav = L.type[b] < nN;
      L.chosen[b] = nav ? -1 : L.tgt[b];
      L.int_action[b] = nav ? 0 : L.type[b] - nN;
    }
    if (L.head != nullptr) {
      nets::ObjectModelBatch in;
      in.z = nets::z_objects(L.online);
      in.attn = nets::attention_objects(L.online);
      in.mask = L.s.mask;
      in.chosen = L.chosen;
      in.action = L.int_action;
      in.z_next = L.z_next;
      in.mask_next = L.s2.mask;
      in.B = B;
      nets::zero_grad(L.head->params);
      st.aux_loss = nets::object_model_loss(*L.head, in, L.cfg.model_beta, L.dz,
                                            L.head->cfg.attention ? L.dattn : nullptr);
      st.aux_capped = static_cast<float>(L.head->capped_fraction);
      extra.dattention = L.head->cfg.attention ? L.dattn : nullptr;
    } else if (L.cobra != nullptr) {
      nets::CobraBatch in;
      in.z = nets::z_objects(L.online);
      in.mask = L.s.mask;
      in.patches = L.s.objects;
      in.chosen = L.chosen;
      in.action = L.int_action;
      in.z_next = L.z_next;
      in.mask_next = L.s2.mask;
      in.patches_next = L.s2.objects;
      in.B = B;
      nets::zero_grad(L.cobra->params);
      st.aux_loss = static_cast<float>(nets::cobra_loss(*L.cobra, in, L.cfg.cobra_beta, L.dz));
    } else {
      st.aux_loss = nets::ocn_loss(nets::z_objects(L.online), L.s.mask, L.z_next, L.s2.mask, B, N,
                                   L.online.d_o, L.cfg.ocn_temperature, L.cfg.ocn_cap,
                                   L.cfg.ocn_beta, L.dz, L.online.scratch, L.cfg.ocn_cap_mode);
    }
    extra.dz_objects = L.dz;
    ex = &extra;
  }
  nets::backward(L.online, L.dq_int, L.dq_nav, ex);

  nets::Params* ps[2] = {&L.online.params, nullptr};
  int nsets = 1;
  if (L.head != nullptr) ps[nsets++] = &L.head->params;
  if (L.cobra != nullptr) ps[nsets++] = &L.cobra->params;
  st.grad_norm = static_cast<float>(nets::clip_grad_norm(ps, nsets, L.cfg.clip));
  nets::adam_step(L.online.params, L.adam, L.cfg.adam);
  if (L.head != nullptr) nets::adam_step(L.head->params, L.head_adam, L.cfg.adam);
  if (L.cobra != nullptr) nets::adam_step(L.cobra->params, L.cobra_adam, L.cfg.adam);
  nets::soft_update(L.target.params, L.online.params, L.cfg.tau);
  ++L.updates;
  return st;
}

void set_pool(Learner& L, nets::ThreadPool* pool) {
  L.online.pool = pool;
  L.target.pool = pool;
  if (L.head != nullptr) L.head->pool = pool;
  if (L.cobra != nullptr) L.cobra->pool = pool;
}

std::uint64_t weights_hash(const Learner& L) {
  std::uint64_t h =
      engine::hash_combine(nets::hash_values(L.online.params), nets::hash_values(L.target.params));
  if (L.head != nullptr) h = engine::hash_combine(h, nets::hash_values(L.head->params));
  if (L.cobra != nullptr) h = engine::hash_combine(h, nets::hash_values(L.cobra->params));
  return h;
}

std::uint64_t learner_hash(const Learner& L) {
  engine::Hasher h;
  h.add_pod(weights_hash(L));
  h.add_pod(nets::hash_all(L.online.params));
  h.add_pod(L.adam);
  h.add_pod(L.rng);
  h.add_pod(L.updates);
  if (L.head != nullptr) {
    h.add_pod(nets::hash_all(L.head->params));
    h.add_pod(L.head_adam);
    h.add_pod(L.head->rng);
  }
  if (L.cobra != nullptr) {
    h.add_pod(nets::hash_all(L.cobra->params));
    h.add_pod(L.cobra_adam);
    h.add_pod(L.cobra->rng);
  }
  return h.finish();
}

}  // namespace agent
