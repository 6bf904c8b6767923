// The vector env: env i is bit-identical to a single env seeded seed + i, for any thread count.
#include "python/src/vector_env.h"

#include <gtest/gtest.h>

#include <vector>

#include "arena/alloc_counter.h"

namespace python {
namespace {

constexpr int kEnvs = 5, kSteps = 120;

int action_of(int env, int step) {
  return (env * 13 + step * 7) % 24;  // navigation and interactions on the first two objects
}

// Per step and env: state hash, reward, terminated, truncated, autoreset.
std::vector<std::uint64_t> run_vector(int threads, int max_steps) {
  VectorCore v;
  vector_init(v, kEnvs, {kitchen::TaskId::FillCup, 32, max_steps}, threads);
  std::vector<float> reward(kEnvs);
  std::vector<std::uint8_t> term(kEnvs), trunc(kEnvs), reset(kEnvs);
  std::vector<std::uint64_t> hash(kEnvs), out;
  std::vector<std::uint8_t> ego(kEnvs * 84 * 84);
  VectorOut o;
  o.obs.ego = ego.data();
  o.reward = reward.data();
  o.terminated = term.data();
  o.truncated = trunc.data();
  o.autoreset = reset.data();
  o.state_hash = hash.data();
  vector_reset(v, 100, o);
  std::vector<std::int64_t> a(kEnvs);
  for (int s = 0; s < kSteps; ++s) {
    for (int i = 0; i < kEnvs; ++i) a[i] = action_of(i, s);
    vector_step(v, a.data(), o);
    for (int i = 0; i < kEnvs; ++i) {
      out.push_back(hash[i]);
      out.push_back(static_cast<std::uint64_t>(static_cast<std::int64_t>(reward[i] * 1000.0f)));
      out.push_back(term[i] * 4u + trunc[i] * 2u + reset[i]);
    }
  }
  vector_close(v);
  return out;
}

TEST(PythonVectorEnv, ThreadCountDoesNotChangeBits) {
  const std::vector<std::uint64_t> one = run_vector(1, 30);
  EXPECT_EQ(run_vector(2, 30), one);
  EXPECT_EQ(run_vector(3, 30), one);
}

TEST(PythonVectorEnv, EqualsSingleEnvsWithNextStepAutoreset) {
  const std::vector<std::uint64_t> vec = run_vector(2, 30);
  for (int i = 0; i < kEnvs; ++i) {
    EnvCore e;
    core_init(e, {kitchen::TaskId::FillCup, 32, 30});
    core_reset(e, 100 + static_cast<std::uint64_t>(i));
    int resets = 0;
    for (int s = 0; s < kSteps; ++s) {
      const std::size_t at = (static_cast<std::size_t>(s) * kEnvs + i) * 3;
      if (e.over) {  // next-step autoreset: this step is a reset with the chain's next seed
        core_reset_next(e);
        ++resets;
        ASSERT_EQ(vec[at + 2], 1u) << "env " << i << " step " << s;
        ASSERT_EQ(vec[at + 1], 0u);
      } else {
        const kitchen::StepResult r = core_step(e, action_of(i, s));
        ASSERT_EQ(vec[at + 1],
                  static_cast<std::uint64_t>(static_cast<std::int64_t>(r.reward * 1000.0f)));
        ASSERT_EQ(vec[at + 2], (r.done && !r.truncated) * 4u + r.truncated * 2u);
      }
      ASSERT_EQ(vec[at], state_hash(e)) << "env " << i << " step " << s;
    }
    EXPECT_GE(resets, 3);  // 120 steps of 30-step episodes
  }
}

// One thread: every step runs on the calling thread, where the counter sees it.
TEST(PythonVectorEnv, StepsAllocateNothing) {
  VectorCore v;
  vector_init(v, 3, {kitchen::TaskId::CookPotato, 32, 40}, 1);
  std::vector<std::uint8_t> ego(3 * 84 * 84);
  std::vector<float> reward(3);
  VectorOut o;
  o.obs.ego = ego.data();
  o.reward = reward.data();
  vector_reset(v, 7, o);
  std::vector<std::int64_t> a(3);
  auto run = [&](int steps) {
    for (int s = 0; s < steps; ++s) {
      for (int i = 0; i < 3; ++i) a[i] = action_of(i, s);
      vector_step(v, a.data(), o);
    }
  };
  run(100);  // warm-up, autoresets included
  arena::AllocGuard guard;
  run(120);
  EXPECT_EQ(guard.allocations(), 0u);
  vector_close(v);
}

TEST(PythonVectorEnv, OutOfRangeActionNamesTheEnv) {
  VectorCore v;
  vector_init(v, 2, {kitchen::TaskId::SliceBread, 32, 500}, 1);
  VectorOut o;
  vector_reset(v, 0, o);
  const std::int64_t a[2] = {0, 999};
  try {
    vector_step(v, a, o);
    FAIL() << "no exception";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("env 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(vector_init(v, 0, {}, 1), std::invalid_argument);
  vector_close(v);
}

}  // namespace
}  // namespace python
