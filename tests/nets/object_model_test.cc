#include "nets/object_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "arena/alloc_counter.h"
#include "tests/nets/grad_check.h"

namespace {

using nets_test::check_grad;
using nets_test::dot;
using nets_test::fill_uniform;

nets::ModelConfig small_dqn() {
  nets::ModelConfig c = nets::compact_config();
  c.objects = nets::ObjectInput::kOracle;  // the head only needs d_o and N
  c.obj.fc_out = 6;
  c.max_batch = 3;
  c.max_objects = 4;
  return c;
}

TEST(ContrastiveLoss, GradientMatchesFiniteDifferences) {
  engine::Rng rng = engine::Rng::from_seed(1);
  const int R = 3, K1 = 5, d = 4;
  std::vector<float> pred(R * d), cands(R * K1 * d), dpred(R * d);
  fill_uniform(pred.data(), pred.size(), rng);
  fill_uniform(cands.data(), cands.size(), rng);
  nets::contrastive_loss(pred.data(), cands.data(), R, K1, d, 0.3f, 85.0f, 1.0f, dpred.data());
  auto loss = [&] {
    return static_cast<double>(
        nets::contrastive_loss(pred.data(), cands.data(), R, K1, d, 0.3f, 85.0f, 1.0f, nullptr));
  };
  check_grad(pred.data(), dpred.data(), pred.size(), loss, "dpred", 1e-3f);
}

// The diagnostic counts the logits the cap leaves without gradient: only those above +m for
// the hard cap, those beyond either side for tanh (a logit at -200 is as flat as one at +200).
TEST(ContrastiveLoss, CappedCountsTheFlatPartOfEachMode) {
  const float pred[1] = {1.0f};
  const float cands[3] = {0.2f, -0.2f, 0.01f};  // logits 200, -200, 10 at tau 1e-3; cap 85
  long hard = -1, soft = -1;
  nets::contrastive_loss(pred, cands, 1, 3, 1, 1e-3f, 85.0f, 1.0f, nullptr, &hard,
                         nets::CapMode::kHard);
  nets::contrastive_loss(pred, cands, 1, 3, 1, 1e-3f, 85.0f, 1.0f, nullptr, &soft,
                         nets::CapMode::kSoft);
  EXPECT_EQ(hard, 1);
  EXPECT_EQ(soft, 2);
}

struct HeadFixture {
  nets::Model dqn{small_dqn(), 1};
  std::vector<float> z, attn, mask, z_next, mask_next, dz, da;
  std::vector<int> chosen{1, -1, 0}, action{3, 0, 7};
  HeadFixture() {
    const int n = 3 * 4 * dqn.d_o;
    engine::Rng rng = engine::Rng::from_seed(2);
    z.resize(n);
    attn.resize(n);
    z_next.resize(n);
    dz.resize(n);
    da.resize(n);
    fill_uniform(z.data(), n, rng);
    fill_uniform(attn.data(), n, rng);
    fill_uniform(z_next.data(), n, rng);
    mask = {1, 1, 0, 0, 1, 1, 1, 1, 1, 0, 1, 0};
    mask_next = {1, 1, 1, 0, 1, 0, 0, 0, 0, 1, 1, 0};
  }
  nets::ObjectModelBatch batch() {
    return nets::ObjectModelBatch{z.data(),      attn.data(),   mask.data(),      chosen.data(),
                                  action.data(), z_next.data(), mask_next.data(), 3};
  }
};

TEST(ObjectModel, GradientsMatchFiniteDifferencesWithFixedNegatives) {
  for (bool attention : {true, false}) {
    HeadFixture f;
    nets::ObjectModelConfig cfg;
    cfg.attention = attention;
    cfg.temperature = 0.5f;  // keep logits below the cap so every entry has a gradient
    cfg.negatives = 4;
    nets::ObjectModel om(f.dqn, cfg, 3);
    const engine::Rng start = om.rng;
    nets::zero_grad(om.params);
    const float l = nets::object_model_loss(om, f.batch(), 1.0f, f.dz.data(), f.da.data());
    EXPECT_GT(l, 0.0f);
    std::vector<float> dz = f.dz, da = f.da;
    auto loss = [&] {
      om.rng = start;  // same negatives on every evaluation
      std::vector<float> tz(f.z.size()), ta(f.z.size());
      std::vector<float> g(om.params.g, om.params.g + om.params.total);
      const double v = nets::object_model_loss(om, f.batch(), 1.0f, tz.data(), ta.data());
      std::copy(g.begin(), g.end(), om.params.g);
      return v;
    };
    for (const nets::ParamInfo& t : om.params.tensors)
      check_grad(nets::value(om.params, t.ref), nets::grad(om.params, t.ref), t.ref.size, loss,
                 t.name, 1e-3f, 2e-3, 3e-2, 12, true);
    check_grad(f.z.data(), dz.data(), f.z.size(), loss, "dz", 1e-3f, 2e-3, 3e-2, 48, true);
    if (attention)
      check_grad(f.attn.data(), da.data(), f.attn.size(), loss, "dattn", 1e-3f, 2e-3, 3e-2, 48,
                 true);
    // the navigation sample (chosen = -1) and absent objects get no gradient
    for (int i = 0; i < 4 * f.dqn.d_o; ++i) EXPECT_EQ(dz[1 * 4 * f.dqn.d_o + i], 0.0f);
    for (int t = 0; t < f.dqn.d_o; ++t) EXPECT_EQ(dz[2 * f.dqn.d_o + t], 0.0f);
  }
}

TEST(ObjectModel, NoInteractionGivesZeroLoss) {
  HeadFixture f;
  f.chosen = {-1, -1, -1};
  nets::ObjectModel om(f.dqn, nets::ObjectModelConfig{}, 3);
  EXPECT_EQ(nets::object_model_loss(om, f.batch(), 1.0f, f.dz.data(), f.da.data()), 0.0f);
  f.chosen = {0, -1, -1};
  f.action = {8, 0, 0};
  EXPECT_THROW(nets::object_model_loss(om, f.batch(), 1.0f, f.dz.data(), f.da.data()),
               std::invalid_argument);
}

TEST(Ocn, GradientMatchesFiniteDifferencesAndSkipsStatesWithOneNextObject) {
  HeadFixture f;
  arena::Arena scratch(1 << 16, "s");
  const int d = f.dqn.d_o;
  std::vector<float> dz(f.z.size());
  const float l = nets::ocn_loss(f.z.data(), f.mask.data(), f.z_next.data(), f.mask_next.data(), 3,
                                 4, d, 0.5f, 85.0f, 1.0f, dz.data(), scratch);
  EXPECT_GT(l, 0.0f);
  std::vector<float> tmp(f.z.size());
  auto loss = [&] {
    return static_cast<double>(nets::ocn_loss(f.z.data(), f.mask.data(), f.z_next.data(),
                                              f.mask_next.data(), 3, 4, d, 0.5f, 85.0f, 1.0f,
                                              tmp.data(), scratch));
  };
  check_grad(f.z.data(), dz.data(), f.z.size(), loss, "dz", 1e-3f, 2e-3, 3e-2, 72);
  // state 1 has one present next object: skipped
  for (int i = 0; i < 4 * d; ++i) EXPECT_EQ(dz[4 * d + i], 0.0f);
}

}  // namespace

namespace {

// Worst case for the heads' scratch: full batch, every object present, all interactions.
struct FullBatch {
  nets::Model dqn;
  std::vector<float> z, attn, mask, dz, da;
  std::vector<int> chosen, action;
  explicit FullBatch(const nets::ModelConfig& c) : dqn(c, 1) {
    const int n = c.max_batch * c.max_objects * dqn.d_o;
    engine::Rng rng = engine::Rng::from_seed(4);
    z.resize(n);
    attn.resize(n);
    dz.resize(n);
    da.resize(n);
    nets_test::fill_uniform(z.data(), n, rng);
    nets_test::fill_uniform(attn.data(), n, rng);
    mask.assign(c.max_batch * c.max_objects, 1.0f);
    for (int b = 0; b < c.max_batch; ++b) {
      chosen.push_back(b % c.max_objects);
      action.push_back(b % c.n_int);
    }
  }
};

TEST(ObjectModel, FullBatchFitsItsScratchAndMakesNoHeapAllocations) {
  nets::ModelConfig c = nets::paper_config();
  c.objects = nets::ObjectInput::kOracle;  // same d_o = 512 as the pixel encoder, cheaper
  FullBatch f(c);
  nets::ObjectModel om(f.dqn, nets::ObjectModelConfig{}, 1);
  nets::ObjectModelBatch in{f.z.data(),      f.attn.data(), f.mask.data(), f.chosen.data(),
                            f.action.data(), f.z.data(),    f.mask.data(), c.max_batch};
  nets::object_model_loss(om, in, 1e-3f, f.dz.data(), f.da.data());  // warm-up
  arena::AllocGuard guard;
  nets::object_model_loss(om, in, 1e-3f, f.dz.data(), f.da.data());
  nets::ocn_loss(f.z.data(), f.mask.data(), f.z.data(), f.mask.data(), c.max_batch, c.max_objects,
                 f.dqn.d_o, 5e-5f, 85.0f, 1.0f, f.dz.data(), om.scratch);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_LT(om.scratch.high_water(), om.scratch.capacity());
  EXPECT_EQ(om.scratch.used(), 0u);
}

}  // namespace

// The prediction `loadkit view` shows: a row per present object (absent rows 0), a function
// of that object's encoding and attention and of the interaction (object and action) only.
TEST(ObjectModelPredict, RowsPerPresentObjectDependOnTheInteraction) {
  HeadFixture f;
  nets::ObjectModel om(f.dqn, nets::ObjectModelConfig{}, 3);
  const int N = 4, d = f.dqn.d_o;
  const float* z = f.z.data();  // frame 0 of the fixture: objects 0 and 1 present
  const float* mask = f.mask.data();
  std::vector<float> a(N * d), b(N * d), c(N * d);
  nets::object_model_predict(om, z, f.attn.data(), mask, 1, 3, a.data());
  for (int i = 0; i < N; ++i) {
    double norm = 0;
    for (int t = 0; t < d; ++t) norm += std::abs(a[i * d + t]);
    if (mask[i] == 0.0f)
      EXPECT_EQ(norm, 0.0) << i;
    else
      EXPECT_GT(norm, 0.0) << i;
  }
  nets::object_model_predict(om, z, f.attn.data(), mask, 1, 4, b.data());
  EXPECT_NE(a, b) << "another action, another prediction";
  nets::object_model_predict(om, z, f.attn.data(), mask, 0, 3, b.data());
  EXPECT_NE(a, b) << "another object acted on, another prediction";
  // row 0 depends on object 0 and the acted-on object 1 only: object 1's attention does not
  // enter row 0
  std::vector<float> attn2(f.attn);
  for (int t = 0; t < d; ++t) attn2[1 * d + t] += 1.0f;
  nets::object_model_predict(om, z, attn2.data(), mask, 1, 3, c.data());
  for (int t = 0; t < d; ++t) EXPECT_EQ(c[t], a[t]);
  EXPECT_NE(c[d], a[d]);
  EXPECT_THROW(nets::object_model_predict(om, z, f.attn.data(), mask, 2, 3, c.data()),
               std::invalid_argument);  // object 2 is absent
  EXPECT_THROW(nets::object_model_predict(om, z, f.attn.data(), mask, 1, 8, c.data()),
               std::invalid_argument);
}

TEST(ObjectModelPredict, NextStepLabelIsTheMostCosineSimilarPresentObject) {
  const float zi[2] = {1.0f, 0.0f};
  const float next[6] = {0.0f, 1.0f, 2.0f, 0.1f, 5.0f, 0.0f};
  const float all[3] = {1, 1, 1}, two[3] = {1, 1, 0}, none[3] = {0, 0, 0};
  EXPECT_EQ(nets::next_step_label(zi, next, all, 3, 2), 2);  // cosine 1 beats 0.998
  EXPECT_EQ(nets::next_step_label(zi, next, two, 3, 2), 1);
  EXPECT_EQ(nets::next_step_label(zi, next, none, 3, 2), -1);
}
