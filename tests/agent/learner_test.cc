#include "agent/learner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "agent/env.h"
#include "agent/train_config.h"
#include "arena/alloc_counter.h"
#include "kitchen/observation.h"
#include "nets/gemm.h"
#include "nets/thread_pool.h"
#include "tests/agent/tiny_config.h"

namespace {

using agent_test::FrameBuf;
using agent_test::tiny_layout;
using agent_test::tiny_net;

using agent_test::spec_of;

// A contextual one-step task: two objects, one bright and one dark, in random slots.
// Pickup on the bright one succeeds (+1, terminal); any other action ends with 0.
FrameBuf bandit_frame(const agent::MemoryLayout& l, int bright_slot) {
  FrameBuf f;
  f.count = 2;
  f.ego.assign(l.ego_bytes, 100);
  f.loc.assign(6, 0.0f);
  f.patches.assign(static_cast<std::size_t>(l.max_objects) * l.patch_bytes, 0);
  for (int i = 0; i < l.patch_bytes; ++i) f.patches[bright_slot * l.patch_bytes + i] = 250;
  for (int i = 0; i < l.patch_bytes; ++i) f.patches[(1 - bright_slot) * l.patch_bytes + i] = 10;
  f.oracle.assign(static_cast<std::size_t>(l.max_objects) * agent::kOracleFloats, 0.0f);
  return f;
}

agent::LearnerConfig fast_config() {
  agent::LearnerConfig c;
  c.batch = 32;
  c.adam.lr = 1e-3f;  // the paper's 1.8e-5 needs ~1e5 updates; the mechanics are the same
  c.clip = 10.0f;
  c.tau = 0.05f;
  return c;
}

TEST(Learner, ActionEncodingRoundTrips) {
  for (int a = 0; a < agent::num_actions(20); ++a)
    EXPECT_EQ(agent::encode_action(agent::decode_action(a)), a);
  const kitchen::Action p = agent::decode_action(8 + 8 * 3 + 6);
  EXPECT_EQ(p.type, static_cast<int>(kitchen::ActionType::Slice));
  EXPECT_EQ(p.target, 3);
}

TEST(Learner, RandomDrawsStayValidAndNavigateAsDocumented) {
  // uniform: 1 / (1 + n) of the draws navigate; type-first: half of them when n > 0
  const int kDraws = 40000;
  for (const agent::RandomDraw d : {agent::RandomDraw::kUniform, agent::RandomDraw::kTypeFirst})
    for (const int n : {0, 1, 4, 20}) {
      engine::Rng rng = engine::Rng::from_seed(7, 0);
      int nav = 0;
      std::vector<int> targets(static_cast<std::size_t>(n > 0 ? n : 1), 0);
      for (int k = 0; k < kDraws; ++k) {
        const int a = agent::random_action(d, n, rng);
        ASSERT_GE(a, 0);
        ASSERT_LT(a, agent::num_actions(n));
        const kitchen::Action act = agent::decode_action(a);
        if (kitchen::is_navigation(act.type))
          ++nav;
        else
          ++targets[act.target];
      }
      const double want = n == 0 ? 1.0 : d == agent::RandomDraw::kUniform ? 1.0 / (1 + n) : 0.5;
      EXPECT_NEAR(static_cast<double>(nav) / kDraws, want, 0.01) << static_cast<int>(d) << " " << n;
      for (int t = 0; t < n; ++t)  // every listed target is drawn about equally often
        EXPECT_NEAR(static_cast<double>(targets[t]) * n / (kDraws - nav), 1.0, 0.15) << t;
    }
}

TEST(Learner, UniformDrawIsTheEpsilonBranchOfChoose) {
  // choose() at epsilon 1 plays exactly the uniform draw's actions from the same rng
  agent::Learner L(tiny_net(), spec_of("aodqn"), fast_config(), 1);
  const agent::MemoryLayout l = tiny_layout();
  FrameBuf f = bandit_frame(l, 0);
  engine::Rng a = engine::Rng::from_seed(5), b = engine::Rng::from_seed(5);
  for (int k = 0; k < 400; ++k) {
    f.count = k % 3;
    a.uniform01f();  // choose's epsilon test
    const int want = agent::random_action(agent::RandomDraw::kUniform, f.count, a);
    const agent::Choice c = agent::choose(L, f.view(l), 1.0f, b, nullptr);
    ASSERT_TRUE(c.random);
    ASSERT_EQ(c.action, want) << k;
  }
}

TEST(Learner, RandomActionsNeverTargetAbsentObjects) {
  agent::Learner L(tiny_net(), spec_of("aodqn"), fast_config(), 1);
  const agent::MemoryLayout l = tiny_layout();
  FrameBuf f = bandit_frame(l, 0);
  f.count = 1;
  engine::Rng rng = engine::Rng::from_seed(2);
  for (int i = 0; i < 2000; ++i) {
    const int a = agent::act(L, f.view(l), i % 2 == 0 ? 1.0f : 0.0f, rng);
    ASSERT_LT(a, agent::num_actions(1));
  }
}

// q_init moves every action's initial value by the same amount (docs/agent.md "Initial Q
// values"), in the online and the target network alike; 0 is the standard init.
TEST(Learner, InitialValueOffsetShiftsEveryActionOfBothNetworks) {
  agent::LearnerConfig c = fast_config();
  agent::Learner plain(tiny_net(), spec_of("oracle"), c, 4);
  c.q_init = -4.0f;
  agent::Learner low(tiny_net(), spec_of("oracle"), c, 4);
  const agent::MemoryLayout l = tiny_layout(/*oracle=*/true);
  FrameBuf f = bandit_frame(l, 1);
  for (std::size_t i = 0; i < f.oracle.size(); ++i) f.oracle[i] = 0.1f * static_cast<float>(i % 7);
  std::vector<float> q0(static_cast<std::size_t>(agent::num_actions(2))), q1 = q0;
  agent::q_values(plain, f.view(l), q0.data());
  agent::q_values(low, f.view(l), q1.data());
  for (std::size_t a = 0; a < q0.size(); ++a) EXPECT_NEAR(q1[a], q0[a] - 4.0f, 1e-5f) << a;
  EXPECT_EQ(nets::hash_values(low.target.params), nets::hash_values(low.online.params));
}

// explain's chooser must play exactly what training and evaluation play at any epsilon:
// the same draws, the greedy action the argmax of the values it reports.
TEST(Learner, ChoosingWithValuesPlaysTheActionsOfAct) {
  agent::Learner L(tiny_net(), spec_of("aodqn"), fast_config(), 3);
  const agent::MemoryLayout l = tiny_layout();
  engine::Rng a_rng = engine::Rng::from_seed(9), c_rng = a_rng;
  std::vector<float> q(static_cast<std::size_t>(agent::num_actions(2))), q2 = q;
  int random = 0, greedy = 0;
  for (int i = 0; i < 400; ++i) {
    FrameBuf f = bandit_frame(l, i % 2);
    const int a = agent::act(L, f.view(l), 0.5f, a_rng);
    const agent::Choice c = agent::choose(L, f.view(l), 0.5f, c_rng, q.data());
    ASSERT_EQ(c.action, a) << "step " << i;
    ASSERT_EQ(c.visible, 2);
    ASSERT_EQ(agent::q_values(L, f.view(l), q2.data()), 2);
    ASSERT_EQ(q, q2);
    if (c.random) {
      ++random;
      continue;
    }
    ++greedy;
    for (float v : q) ASSERT_LE(v, q[static_cast<std::size_t>(c.action)]);
    ASSERT_EQ(c.action, agent::greedy_action(L, f.view(l)));
  }
  EXPECT_GT(random, 150);  // both branches were exercised
  EXPECT_GT(greedy, 150);
}

TEST(Learner, DoubleDqnLearnsTheRewardingInteraction) {
  const agent::MemoryLayout l = tiny_layout();
  agent::Learner L(tiny_net(), spec_of("aodqn"), fast_config(), 7);
  agent::ExperienceMemory main, sil;
  agent::memory_init(main, l, 4096, 4096 * 3, "main");
  agent::memory_init(sil, l, 64, 192, "sil");
  engine::Rng env = engine::Rng::from_seed(11);
  const FrameBuf end = bandit_frame(l, 0);
  for (int i = 0; i < 1500; ++i) {
    const int slot = static_cast<int>(env.below(2));
    const FrameBuf f = bandit_frame(l, slot);
    const int a = static_cast<int>(env.below(agent::num_actions(2)));
    const kitchen::Action act = agent::decode_action(a);
    const bool win =
        act.type == static_cast<int>(kitchen::ActionType::Pickup) && act.target == slot;
    agent::memory_begin(main, f.view(l));
    agent::memory_step(main, act.type, act.target, win ? 1.0f : 0.0f, true, end.view(l));
  }
  for (int u = 0; u < 600; ++u) agent::update(L, main, sil);
  int correct = 0;
  for (int slot = 0; slot < 2; ++slot) {
    const FrameBuf f = bandit_frame(l, slot);
    const kitchen::Action a = agent::decode_action(agent::greedy_action(L, f.view(l)));
    correct += a.type == static_cast<int>(kitchen::ActionType::Pickup) && a.target == slot;
  }
  EXPECT_EQ(correct, 2);
}

// Truncation is not terminal: a non-terminal transition bootstraps from the target net,
// so with reward 0 its TD target is gamma * Q_target(s', a*) rather than 0.
TEST(Learner, NonTerminalTransitionsBootstrap) {
  const agent::MemoryLayout l = tiny_layout();
  agent::LearnerConfig c = fast_config();
  c.adam.lr = 0.0f;  // keep the network fixed: we look at the loss only
  agent::Learner L(tiny_net(), spec_of("aodqn"), c, 3);
  agent::ExperienceMemory a, b, sil;
  agent::memory_init(a, l, 8, 24, "terminal");
  agent::memory_init(b, l, 8, 24, "bootstrap");
  agent::memory_init(sil, l, 8, 24, "sil");
  const FrameBuf f = bandit_frame(l, 0), g = bandit_frame(l, 1);
  agent::memory_begin(a, f.view(l));
  agent::memory_step(a, 0, 0, 0.0f, true, g.view(l));
  agent::memory_begin(b, f.view(l));
  agent::memory_step(b, 0, 0, 0.0f, false, g.view(l));
  const float q = agent::update(L, a, sil).q_mean;
  const agent::UpdateStats st_a = agent::update(L, a, sil);
  const agent::UpdateStats st_b = agent::update(L, b, sil);
  EXPECT_NEAR(st_a.td_loss, q * q, 1e-6f);
  EXPECT_NE(st_a.td_loss, st_b.td_loss);
}

TEST(Learner, SamplesSilSevenToOne) {
  const agent::MemoryLayout l = tiny_layout();
  agent::Learner L(tiny_net(), spec_of("aodqn"), fast_config(), 5);
  agent::ExperienceMemory main, sil;
  agent::memory_init(main, l, 64, 192, "main");
  agent::memory_init(sil, l, 64, 192, "sil");
  const FrameBuf f = bandit_frame(l, 0);
  agent::memory_begin(main, f.view(l));
  agent::memory_step(main, 0, 0, 0.0f, false, f.view(l));
  agent::memory_begin(sil, f.view(l));
  agent::memory_step(sil, 8, 0, 1.0f, true, f.view(l));
  int from_sil = 0, total = 0;
  for (int u = 0; u < 150; ++u) {
    from_sil += agent::update(L, main, sil).from_sil;
    total += L.cfg.batch;
  }
  const double frac = static_cast<double>(from_sil) / total;
  EXPECT_NEAR(frac, 1.0 / 8.0, 0.02) << from_sil << " of " << total;
  // an empty SIL buffer is never drawn from
  agent::ExperienceMemory empty;
  agent::memory_init(empty, l, 8, 24, "empty");
  EXPECT_EQ(agent::update(L, main, empty).from_sil, 0);
}

// One episode of the bandit frame into m: `moves` step-penalty moves, then a success.
void record_success(agent::ExperienceMemory& m, const agent::MemoryLayout& l, const FrameBuf& f,
                    int moves, float success_reward) {
  agent::memory_begin(m, f.view(l));
  for (int t = 0; t < moves; ++t) agent::memory_step(m, 0, 0, -0.04f, false, f.view(l));
  agent::memory_step(m, 8, 0, success_reward, true, f.view(l));
}

// With the return bound, a SIL sample's TD target is max(y, G): at values far below every
// return (q_init -50) each SIL target is the return of its transition; without it, the
// bootstrapped y near -50. Regular samples are never bounded.
TEST(Learner, SilReturnBoundLiftsTargetsToTheEpisodesReturn) {
  const agent::MemoryLayout l = tiny_layout();
  agent::LearnerConfig c = fast_config();
  c.adam.lr = 0.0f;  // look at the targets only
  c.q_init = -50.0f;
  c.sil_fraction = 1.0f;
  agent::ExperienceMemory main, sil;
  agent::memory_init(main, l, 64, 192, "main");
  agent::memory_init(sil, l, 64, 192, "sil");
  const FrameBuf f = bandit_frame(l, 0);
  record_success(sil, l, f, 3, 1.0f);
  agent::memory_begin(main, f.view(l));
  agent::memory_step(main, 0, 0, -0.04f, false, f.view(l));
  std::vector<float> returns;
  for (std::uint64_t seq = 0; seq < 4; ++seq) {
    float g = 0;
    ASSERT_TRUE(agent::memory_return_to_success(sil, seq, c.gamma, &g));
    returns.push_back(g);
  }
  for (bool bound : {false, true}) {
    c.sil_return_bound = bound;
    agent::Learner L(tiny_net(), spec_of("aodqn"), c, 3);
    agent::update(L, main, sil);  // warm-up
    arena::AllocGuard guard;      // the return walk is in the hot path: no heap
    const agent::UpdateStats st = agent::update(L, main, sil);
    EXPECT_EQ(guard.allocations(), 0u);
    EXPECT_EQ(st.from_sil, c.batch);
    int terminal = 0;  // a success transition's target is its reward, which no bound exceeds
    for (int b = 0; b < c.batch; ++b) terminal += L.term[b];
    EXPECT_EQ(st.bound_lifts, bound ? c.batch - terminal : 0);
    for (int b = 0; b < c.batch; ++b) {
      if (L.term[b]) {
        EXPECT_FLOAT_EQ(L.y[b], 1.0f);
      } else if (bound) {
        EXPECT_NE(std::find(returns.begin(), returns.end(), L.y[b]), returns.end()) << L.y[b];
      } else {
        EXPECT_LT(L.y[b], -40.0f);
      }
    }
  }
  // regular samples: the bound never applies
  c.sil_fraction = 0.0f;
  agent::Learner R(tiny_net(), spec_of("aodqn"), c, 3);
  EXPECT_EQ(agent::update(R, main, sil).bound_lifts, 0);
}

// The kitchen's rewards bound every return to [-step_penalty / (1 - gamma), success_reward
// - step_penalty] = [-4, 0.96]. With the bounds set, a target the target net puts outside
// them (q_init +50 or -50, far past both) is clamped to the nearer one; a success's target
// is its reward, inside them. Without them, the bootstrapped targets stay near +-50.
TEST(Learner, TdTargetBoundsClampTargetsToTheReturnsTheRewardsAllow) {
  agent::LearnerConfig bounds = fast_config();
  agent::set_td_target_bounds(bounds, 0.04f, 1.0f);
  EXPECT_FLOAT_EQ(bounds.target_max, 0.96f);
  EXPECT_NEAR(bounds.target_min, -4.0f, 1e-5f);  // 0.04 / (1 - 0.99) in floats
  const agent::MemoryLayout l = tiny_layout();
  agent::ExperienceMemory main, sil;
  agent::memory_init(main, l, 64, 192, "main");
  agent::memory_init(sil, l, 64, 192, "sil");
  const FrameBuf f = bandit_frame(l, 0);
  record_success(main, l, f, 3, 0.96f);
  for (const float q_init : {50.0f, -50.0f}) {
    for (const bool bounded : {false, true}) {
      agent::LearnerConfig c = bounded ? bounds : fast_config();
      c.adam.lr = 0.0f;  // look at the targets only
      c.q_init = q_init;
      agent::Learner L(tiny_net(), spec_of("aodqn"), c, 3);
      agent::update(L, main, sil);  // warm-up
      arena::AllocGuard guard;
      const agent::UpdateStats st = agent::update(L, main, sil);
      EXPECT_EQ(guard.allocations(), 0u);
      int terminal = 0;
      for (int b = 0; b < c.batch; ++b) terminal += L.term[b];
      ASSERT_GT(terminal, 0);
      ASSERT_LT(terminal, c.batch);
      EXPECT_EQ(st.target_clamps, bounded ? c.batch - terminal : 0) << q_init;
      for (int b = 0; b < c.batch; ++b) {
        if (L.term[b])
          EXPECT_FLOAT_EQ(L.y[b], 0.96f);
        else if (bounded)
          EXPECT_EQ(L.y[b], q_init > 0 ? bounds.target_max : bounds.target_min) << q_init;
        else
          EXPECT_GT(std::abs(L.y[b]), 40.0f) << q_init;
      }
    }
  }
}

class LearnerPerAgent : public ::testing::TestWithParam<const char*> {};

TEST_P(LearnerPerAgent, UpdatesDeterministicallyWithoutAllocating) {
  const agent::AgentSpec s = spec_of(GetParam());
  const bool oracle = !agent::uses_pixels(s);
  const agent::MemoryLayout l = tiny_layout(oracle);
  agent::ExperienceMemory main, sil;
  agent::memory_init(main, l, 256, 768, "main");
  agent::memory_init(sil, l, 64, 192, "sil");
  engine::Rng env = engine::Rng::from_seed(4);
  agent::memory_begin(main, agent_test::make_frame(l, 2, 0).view(l));
  for (int t = 1; t < 200; ++t) {
    const FrameBuf f = agent_test::make_frame(l, 1 + static_cast<int>(env.below(3)), t);
    const int a = static_cast<int>(env.below(agent::num_actions(1)));
    const kitchen::Action act = agent::decode_action(a);
    agent::memory_step(main, act.type, act.target, -0.04f, t % 50 == 0, f.view(l));
    if (t % 50 == 0) agent::memory_begin(main, f.view(l));
  }
  agent::memory_copy_episode(main, 100, sil);
  std::uint64_t hashes[2];
  for (int run = 0; run < 2; ++run) {
    agent::Learner L(tiny_net(), s, fast_config(), 9);
    for (int u = 0; u < 3; ++u) agent::update(L, main, sil);  // warm up
    arena::AllocGuard guard;
    float aux = 0.0f;
    for (int u = 0; u < 5; ++u) aux += agent::update(L, main, sil).aux_loss;
    engine::Rng explore = engine::Rng::from_seed(1);
    for (int i = 0; i < 5; ++i) agent::act(L, agent::memory_frame(main, 10), 0.5f, explore);
    EXPECT_EQ(guard.allocations(), 0u) << GetParam();
    if (s.aux != agent::Aux::kNone) {
      EXPECT_GT(aux, 0.0f) << "auxiliary loss not wired";
    }
    hashes[run] = agent::learner_hash(L);
  }
  EXPECT_EQ(hashes[0], hashes[1]);
}

// Acting between updates (training) must see the network that acting alone (evaluation)
// sees: with lr 0 an update leaves the weights as they are, so the Q values of a frame with
// fewer objects than the batch rows had must not change (no state of the batch-50 forward
// may leak into the batch-1 one).
TEST_P(LearnerPerAgent, ActingAfterAnUpdateSeesTheSameNetwork) {
  const agent::AgentSpec s = spec_of(GetParam());
  const agent::MemoryLayout l = tiny_layout(!agent::uses_pixels(s));
  agent::ExperienceMemory main, sil;
  agent::memory_init(main, l, 256, 768, "main");
  agent::memory_init(sil, l, 64, 192, "sil");
  agent::memory_begin(main, agent_test::make_frame(l, 3, 0).view(l));
  for (int t = 1; t < 60; ++t)
    agent::memory_step(main, 8, static_cast<std::uint8_t>(t % 3), -0.04f, false,
                       agent_test::make_frame(l, 3, t).view(l));
  agent::LearnerConfig c = fast_config();
  c.adam.lr = 0.0f;
  agent::Learner L(tiny_net(), s, c, 5);
  const FrameBuf f = agent_test::make_frame(l, 1, 77);
  std::vector<float> before(static_cast<std::size_t>(agent::num_actions(1))), after = before;
  agent::q_values(L, f.view(l), before.data());
  const std::uint64_t weights = nets::hash_values(L.online.params);
  for (int u = 0; u < 3; ++u) agent::update(L, main, sil);
  ASSERT_EQ(nets::hash_values(L.online.params), weights) << "lr 0 changed the weights";
  agent::q_values(L, f.view(l), after.data());
  EXPECT_EQ(after, before) << GetParam();
}

// Every parameter bit after updates with 1, 2 and 3 threads, at the tiny network (every
// product the split rules allow is split: threshold 0) and at the compact preset (the real
// shapes, default threshold). A warmed-up update at 2 threads still makes no allocation on
// any thread (the pool adds its workers' counts to the guard).
void fill_memories(const agent::MemoryLayout& l, agent::ExperienceMemory& main,
                   agent::ExperienceMemory& sil) {
  agent::memory_init(main, l, 256, 256 * l.max_objects, "main");
  agent::memory_init(sil, l, 64, 64 * l.max_objects, "sil");
  engine::Rng env = engine::Rng::from_seed(4);
  agent::memory_begin(main, agent_test::make_frame(l, 2, 0).view(l));
  for (int t = 1; t < 120; ++t) {
    const int count = 1 + static_cast<int>(env.below(static_cast<std::uint64_t>(l.max_objects)));
    const FrameBuf f = agent_test::make_frame(l, count, t);
    const kitchen::Action act =
        agent::decode_action(static_cast<int>(env.below(agent::num_actions(1))));
    agent::memory_step(main, act.type, act.target, t % 40 == 0 ? 1.0f : -0.04f, t % 40 == 0,
                       f.view(l));
    if (t % 40 == 0) agent::memory_begin(main, f.view(l));
  }
  agent::memory_copy_episode(main, 60, sil);
}

std::vector<std::uint8_t> every_parameter_byte(const agent::Learner& L) {
  std::vector<std::uint8_t> out;
  auto add = [&](const nets::Params& p) {
    for (const float* a : {p.w, p.m, p.v}) {
      const auto* b = reinterpret_cast<const std::uint8_t*>(a);
      out.insert(out.end(), b, b + p.total * sizeof(float));
    }
  };
  add(L.online.params);
  add(L.target.params);
  if (L.head != nullptr) add(L.head->params);
  if (L.cobra != nullptr) add(L.cobra->params);
  return out;
}

void expect_thread_invariant(const char* slug, const nets::ModelConfig& net, int updates) {
  const agent::AgentSpec s = spec_of(slug);
  agent::MemoryLayout l;
  l.ego_bytes = net.ego_size * net.ego_size;
  l.patch_bytes = agent::uses_pixels(s) ? net.patch * net.patch : 0;
  l.oracle = !agent::uses_pixels(s);
  l.max_objects = net.max_objects;
  agent::ExperienceMemory main, sil;
  fill_memories(l, main, sil);
  agent::LearnerConfig c = agent::learner_config_for(net);
  c.adam.lr = 1e-3f;  // large steps: a one-ulp difference anywhere grows visibly
  std::vector<std::uint8_t> first;
  std::uint64_t first_hash = 0;
  for (int threads : {1, 2, 3}) {
    nets::ThreadPool pool(threads);
    agent::Learner L(net, s, c, 11);
    agent::set_pool(L, &pool);
    agent::UpdateStats st;
    for (int u = 0; u < updates; ++u) st = agent::update(L, main, sil);
    if (threads == 2) {
      arena::AllocGuard guard;
      agent::update(L, main, sil);
      EXPECT_EQ(guard.allocations(), 0u) << slug << " at 2 threads";
    } else {
      agent::update(L, main, sil);
    }
    if (threads > 1) {
      EXPECT_GT(pool.parallel_regions(), 10u) << slug << ": no product was split";
    }
    const std::vector<std::uint8_t> bytes = every_parameter_byte(L);
    if (threads == 1) {
      first = bytes;
      first_hash = agent::learner_hash(L);
      continue;
    }
    EXPECT_EQ(agent::learner_hash(L), first_hash) << slug << " at " << threads << " threads";
    ASSERT_EQ(bytes.size(), first.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < bytes.size(); ++i) differ += bytes[i] != first[i] ? 1 : 0;
    EXPECT_EQ(differ, 0u) << slug << " at " << threads << " threads: parameter bytes differ";
  }
}

class LearnerThreads : public ::testing::TestWithParam<const char*> {};

TEST_P(LearnerThreads, UpdatesAreBitIdenticalAtOneTwoAndThreeThreads) {
  const double saved = nets::min_task_macs();
  nets::set_min_task_macs(0);
  nets::ModelConfig tiny = tiny_net();
  expect_thread_invariant(GetParam(), tiny, 3);
  nets::set_min_task_macs(saved);
}

TEST(LearnerThreads, CompactPresetUpdatesAreBitIdenticalAtOneTwoAndThreeThreads) {
  expect_thread_invariant("load", nets::compact_config(), 1);
}

INSTANTIATE_TEST_SUITE_P(Agents, LearnerThreads,
                         ::testing::Values("load", "cobra", "oracle", "dqn", "dqn-avg"));

INSTANTIATE_TEST_SUITE_P(Agents, LearnerPerAgent,
                         ::testing::Values("aodqn", "load", "ocn", "cobra", "oracle", "dqn",
                                           "dqn-avg", "load-noattn", "oracle-category"));

}  // namespace

// The observation contract: a network whose input widths disagree with the kitchen's
// observation is refused when the Learner is built, naming the field; the presets agree.
TEST(Learner, RefusesANetworkThatDisagreesWithTheObservation) {
  for (const char* preset : {"tiny", "compact", "paper"}) {
    const nets::ModelConfig net = agent::net_config(preset);
    EXPECT_NO_THROW(agent::check_network_inputs(net)) << preset;
    EXPECT_EQ(net.ego_size, kitchen::kEgoSize) << preset;
    EXPECT_EQ(net.loc_in, kitchen::kLocSize) << preset;
    EXPECT_EQ(net.max_objects, kitchen::kMaxVisible) << preset;
    EXPECT_EQ(net.oracle_features, kitchen::kOracleFeatures) << preset;
  }
  auto refused = [](nets::ModelConfig net, const char* field) {
    try {
      agent::Learner L(net, spec_of("oracle"), fast_config(), 1);
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
      return true;
    }
    return false;
  };
  nets::ModelConfig loc = tiny_net();
  loc.loc_in = kitchen::kLocSize + 1;
  EXPECT_TRUE(refused(loc, "loc_in"));
  nets::ModelConfig features = tiny_net();
  features.oracle_features = kitchen::kOracleFeatures - 1;
  EXPECT_TRUE(refused(features, "oracle_features"));
  nets::ModelConfig categories = tiny_net();
  categories.oracle_categories = kitchen::kObjectCategories - 1;
  EXPECT_TRUE(refused(categories, "oracle_categories"));
  EXPECT_FALSE(refused(tiny_net(), ""));
}

// A run's network against the frames of its environment: ego side, object slots, patches.
TEST(Learner, ObservationContractComparesTheNetworkWithItsFrames) {
  agent::Env env;
  agent::env_init(env, kitchen::TaskId::FillCup, kitchen::kPatchSmall);
  const agent::MemoryLayout pixels = agent::env_layout(env, true, false);
  const agent::MemoryLayout oracle = agent::env_layout(env, false, true);
  nets::ModelConfig net = agent::net_config("tiny");
  EXPECT_NO_THROW(agent::check_observation_contract(net, pixels));
  nets::ModelConfig ego = net;
  ego.ego_size = kitchen::kEgoSize - 1;
  EXPECT_THROW(agent::check_observation_contract(ego, pixels), std::invalid_argument);
  nets::ModelConfig slots = net;
  slots.max_objects = kitchen::kMaxVisible - 1;
  EXPECT_THROW(agent::check_observation_contract(slots, pixels), std::invalid_argument);
  nets::ModelConfig patch = net;
  patch.patch = kitchen::kPatchLarge;
  EXPECT_THROW(agent::check_observation_contract(patch, pixels), std::invalid_argument);
  nets::ModelConfig reads_oracle = net;
  reads_oracle.objects = nets::ObjectInput::kOracle;
  EXPECT_NO_THROW(agent::check_observation_contract(reads_oracle, oracle));
  EXPECT_THROW(agent::check_observation_contract(reads_oracle, pixels), std::invalid_argument);
}
