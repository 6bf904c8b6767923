// Two models' forward passes side by side on a pool, one task each, as the learner runs the
// online and the target pass over s' (agent/learner.cc): the bits of the passes run one after
// the other. scripts/tsan_pool.sh runs this file under ThreadSanitizer for races.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "engine/rng.h"
#include "nets/models.h"
#include "nets/thread_pool.h"

namespace {

struct Outputs {
  std::vector<float> q_int, q_nav, z;
};

Outputs copy_out(const nets::Model& m, const nets::QOut& q, int B) {
  const int N = m.cfg.max_objects;
  Outputs o;
  o.q_int.assign(q.q_int, q.q_int + static_cast<std::size_t>(B) * N * m.cfg.n_int);
  o.q_nav.assign(q.q_nav, q.q_nav + static_cast<std::size_t>(B) * m.cfg.n_nav);
  const float* z = nets::z_objects(m);
  o.z.assign(z, z + static_cast<std::size_t>(B) * N * m.d_o);
  return o;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

TEST(SideBySide, TwoModelsForwardOnTwoThreadsGiveTheBitsOfOneAfterTheOther) {
  nets::ModelConfig cfg = nets::compact_config();
  cfg.max_batch = 4;
  const int B = cfg.max_batch, N = cfg.max_objects, P = cfg.patch, E = cfg.ego_size;
  engine::Rng rng = engine::Rng::from_seed(11);
  std::vector<float> ego(static_cast<std::size_t>(B) * E * E), loc(B * cfg.loc_in);
  std::vector<float> patches(static_cast<std::size_t>(B) * N * P * P), mask(B * N);
  for (float& v : ego) v = rng.uniformf(0, 1);
  for (float& v : loc) v = rng.uniformf(-1, 1);
  for (float& v : patches) v = rng.uniformf(0, 1);
  for (int i = 0; i < B * N; ++i) mask[i] = i % 3 == 0 ? 1.0f : 0.0f;
  const nets::Batch in{ego.data(), loc.data(), patches.data(), nullptr, mask.data(), B};

  nets::Model online(cfg, 1), target(cfg, 2);
  const Outputs a = copy_out(online, nets::forward(online, in), B);
  const Outputs b = copy_out(target, nets::forward(target, in), B);
  ASSERT_FALSE(same_bits(a.q_int, b.q_int));  // two different models

  nets::ThreadPool pool(2);
  online.pool = &pool;
  target.pool = &pool;
  for (int round = 0; round < 4; ++round) {
    nets::QOut qa, qb;
    nets::parallel_for(&pool, 2, [&](int t, int) {
      if (t == 0)
        qa = nets::forward(online, in);
      else
        qb = nets::forward(target, in);
    });
    const Outputs a2 = copy_out(online, qa, B), b2 = copy_out(target, qb, B);
    EXPECT_TRUE(same_bits(a2.q_int, a.q_int) && same_bits(a2.q_nav, a.q_nav) &&
                same_bits(a2.z, a.z))
        << "round " << round;
    EXPECT_TRUE(same_bits(b2.q_int, b.q_int) && same_bits(b2.q_nav, b.q_nav) &&
                same_bits(b2.z, b.z))
        << "round " << round;
  }
}

}  // namespace
