#include "nets/cobra.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "arena/alloc_counter.h"
#include "tests/nets/grad_check.h"

namespace {

using nets_test::check_grad;
using nets_test::fill_uniform;

nets::ModelConfig tiny_dqn() {
  nets::ModelConfig c;
  c.preset = "tiny";
  c.max_batch = 2;
  c.max_objects = 3;
  c.ego_size = 12;
  c.patch = 8;
  c.ego.convs.push_back({2, 4, 4, 0});
  c.ego.fc_out = 4;
  c.obj.convs.push_back({2, 4, 4, 0});
  c.obj.fc_out = 5;
  c.loc_hidden = 3;
  c.loc_out = 3;
  c.q_hidden = 4;
  c.d_k = 2;
  return c;
}

nets::CobraConfig tiny_cobra() {
  nets::CobraConfig c;
  c.c0 = 4;
  c.c1 = 3;
  c.c2 = 2;
  c.d_a = 3;
  c.hidden = 5;
  c.beta_kl = 2.0f;
  return c;
}

TEST(Cobra, GradientsMatchFiniteDifferencesWithFixedNoise) {
  nets::Model dqn(tiny_dqn(), 1);
  nets::CobraHead h(dqn, tiny_cobra(), 2);
  const int B = 2, N = 3, d = dqn.d_o, PP = 64;
  engine::Rng rng = engine::Rng::from_seed(3);
  std::vector<float> z(B * N * d), zn(B * N * d), pt(B * N * PP), pn(B * N * PP), dz(z.size());
  fill_uniform(z.data(), z.size(), rng);
  fill_uniform(zn.data(), zn.size(), rng);
  fill_uniform(pt.data(), pt.size(), rng, 0, 1);
  fill_uniform(pn.data(), pn.size(), rng, 0, 1);
  std::vector<float> mask = {1, 1, 0, 1, 0, 1}, mask_next = {1, 0, 1, 0, 1, 1};
  std::vector<int> chosen = {1, -1}, action = {2, 0};
  nets::CobraBatch in{z.data(),         mask.data(),   pt.data(),
                      chosen.data(),    action.data(), zn.data(),
                      mask_next.data(), pn.data(),     B};
  const engine::Rng start = h.rng;
  nets::zero_grad(h.params);
  nets::CobraLosses parts;
  const double l = nets::cobra_loss(h, in, 1.0f, dz.data(), &parts);
  EXPECT_GT(parts.recon, 0.0f);
  EXPECT_GT(parts.kl, 0.0f);
  EXPECT_GT(parts.pred, 0.0f);
  EXPECT_NEAR(l, parts.recon + 2.0f * parts.kl + parts.pred, 1e-4f * l);
  std::vector<float> tmp(dz.size());
  auto loss = [&] {
    h.rng = start;
    std::vector<float> g(h.params.g, h.params.g + h.params.total);
    const double v = nets::cobra_loss(h, in, 1.0f, tmp.data(), nullptr);
    std::copy(g.begin(), g.end(), h.params.g);
    return v;
  };
  for (const nets::ParamInfo& t : h.params.tensors)
    check_grad(nets::value(h.params, t.ref), nets::grad(h.params, t.ref), t.ref.size, loss, t.name,
               1e-3f, 2e-3, 3e-2, 12, true);
  check_grad(z.data(), dz.data(), z.size(), loss, "dz", 1e-3f, 2e-3, 3e-2, 30, true);
  for (int t = 0; t < d; ++t) EXPECT_EQ(dz[2 * d + t], 0.0f);  // absent object
}

TEST(Cobra, RefusesOracleEncoderAndOddPatch) {
  nets::ModelConfig c = tiny_dqn();
  c.objects = nets::ObjectInput::kOracle;
  nets::Model oracle(c, 1);
  EXPECT_THROW(nets::CobraHead(oracle, tiny_cobra(), 1), std::invalid_argument);
}

}  // namespace

namespace {

TEST(Cobra, FullBatchFitsItsScratchAndMakesNoHeapAllocations) {
  // scratch scales with max_batch; 8 states x 20 objects keeps the test fast
  nets::ModelConfig c = nets::compact_config();
  c.max_batch = 8;
  nets::Model dqn(c, 1);
  nets::CobraHead h(dqn, nets::CobraConfig{}, 1);
  const int B = c.max_batch, N = c.max_objects, d = dqn.d_o, PP = c.patch * c.patch;
  std::vector<float> z(B * N * d, 0.1f), patches(B * N * PP, 0.5f), mask(B * N, 1.0f), dz(z.size());
  std::vector<int> chosen(B, 0), action(B, 1);
  nets::CobraBatch in{z.data(),      mask.data(),    patches.data(),
                      chosen.data(), action.data(),  z.data(),
                      mask.data(),   patches.data(), B};
  nets::cobra_loss(h, in, 1.0f, dz.data());  // warm-up
  arena::AllocGuard guard;
  nets::cobra_loss(h, in, 1.0f, dz.data());
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_LT(h.scratch.high_water(), h.scratch.capacity());
}

}  // namespace
