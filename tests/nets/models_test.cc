#include "nets/models.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "arena/alloc_counter.h"
#include "tests/nets/grad_check.h"

namespace {

using nets_test::check_grad;
using nets_test::dot;
using nets_test::fill_uniform;

// A tiny model with every branch of the real ones (same code path, small shapes).
nets::ModelConfig tiny(nets::Variant v, nets::ObjectInput o = nets::ObjectInput::kPixels) {
  nets::ModelConfig c;
  c.preset = "tiny";
  c.variant = v;
  c.objects = o;
  c.max_batch = 3;
  c.max_objects = 4;
  c.ego_size = 20;
  c.patch = 8;
  c.ego.convs.push_back({3, 4, 2, 0});  // 20 -> 9
  c.ego.convs.push_back({4, 3, 2, 0});  // 9 -> 4
  c.ego.fc_out = 6;
  c.obj.convs.push_back({3, 3, 2, 1});  // 8 -> 4
  c.obj.fc_out = 5;
  c.loc_hidden = 4;
  c.loc_out = 3;
  c.oracle_hidden = 6;
  c.q_hidden = 7;
  c.d_k = 3;
  return c;
}

struct Inputs {
  std::vector<float> ego, loc, patches, oracle, mask, r_int, r_nav;
  nets::Batch batch(int B) const {
    return nets::Batch{ego.data(), loc.data(), patches.data(), oracle.data(), mask.data(), B};
  }
};

Inputs make_inputs(const nets::ModelConfig& c, int B, std::uint64_t seed) {
  engine::Rng rng = engine::Rng::from_seed(seed);
  Inputs in;
  const int N = c.max_objects;
  in.ego.resize(B * c.ego_size * c.ego_size);
  in.loc.resize(B * c.loc_in);
  in.patches.resize(B * N * c.patch * c.patch);
  in.oracle.resize(B * N * c.oracle_features);
  in.mask.resize(B * N);
  in.r_int.resize(B * N * c.n_int);
  in.r_nav.resize(B * c.n_nav);
  fill_uniform(in.ego.data(), in.ego.size(), rng, 0, 1);
  fill_uniform(in.loc.data(), in.loc.size(), rng);
  fill_uniform(in.patches.data(), in.patches.size(), rng, 0, 1);
  fill_uniform(in.oracle.data(), in.oracle.size(), rng, 0, 2);
  for (int b = 0; b < B; ++b)
    for (int j = 0; j < N; ++j) in.mask[b * N + j] = j <= b ? 1.0f : 0.0f;  // 1..B present
  fill_uniform(in.r_int.data(), in.r_int.size(), rng);
  fill_uniform(in.r_nav.data(), in.r_nav.size(), rng);
  return in;
}

double q_loss(nets::Model& m, const Inputs& in, int B) {
  nets::QOut q = nets::forward(m, in.batch(B));
  double s = dot(q.q_nav, in.r_nav.data(), B * m.cfg.n_nav);
  for (int r = 0; r < B * m.cfg.max_objects; ++r)
    if (in.mask[r] != 0.0f)
      s += dot(q.q_int + r * m.cfg.n_int, in.r_int.data() + r * m.cfg.n_int, m.cfg.n_int);
  return s;
}

struct VariantCase {
  nets::Variant v;
  nets::ObjectInput o;
};
class ModelGrad : public ::testing::TestWithParam<VariantCase> {};

TEST_P(ModelGrad, BackwardMatchesFiniteDifferencesOnEveryTensor) {
  nets::Model m(tiny(GetParam().v, GetParam().o), 11);
  const int B = 3;
  Inputs in = make_inputs(m.cfg, B, 12);
  nets::forward(m, in.batch(B));
  nets::zero_grad(m.params);
  nets::backward(m, in.r_int.data(), in.r_nav.data());
  auto loss = [&] { return q_loss(m, in, B); };
  for (const nets::ParamInfo& t : m.params.tensors)
    check_grad(nets::value(m.params, t.ref), nets::grad(m.params, t.ref), t.ref.size, loss, t.name,
               1e-3f, 2e-3, 3e-2, 12, true);
}

INSTANTIATE_TEST_SUITE_P(
    Variants, ModelGrad,
    ::testing::Values(VariantCase{nets::Variant::kAttention, nets::ObjectInput::kPixels},
                      VariantCase{nets::Variant::kNoAttention, nets::ObjectInput::kPixels},
                      VariantCase{nets::Variant::kMeanPool, nets::ObjectInput::kPixels},
                      VariantCase{nets::Variant::kAttention, nets::ObjectInput::kOracle},
                      VariantCase{nets::Variant::kAttention, nets::ObjectInput::kOracleCategory}));

TEST(Model, ExtraGradientsFromAuxHeadsMatchFiniteDifferences) {
  nets::Model m(tiny(nets::Variant::kAttention), 13);
  const int B = 2, BN = B * m.cfg.max_objects;
  Inputs in = make_inputs(m.cfg, B, 14);
  engine::Rng rng = engine::Rng::from_seed(15);
  std::vector<float> rz(BN * m.d_o), ra(BN * m.d_o), zero_int(BN * 8, 0.f), zero_nav(B * 8, 0.f);
  fill_uniform(rz.data(), rz.size(), rng);
  fill_uniform(ra.data(), ra.size(), rng);
  nets::forward(m, in.batch(B));
  nets::zero_grad(m.params);
  nets::ExtraGrads extra{rz.data(), ra.data()};
  nets::backward(m, zero_int.data(), zero_nav.data(), &extra);
  auto loss = [&] {
    nets::forward(m, in.batch(B));
    return dot(nets::z_objects(m), rz.data(), rz.size()) +
           dot(nets::attention_objects(m), ra.data(), ra.size());
  };
  for (const nets::ParamInfo& t : m.params.tensors)
    check_grad(nets::value(m.params, t.ref), nets::grad(m.params, t.ref), t.ref.size, loss, t.name,
               1e-3f, 2e-3, 3e-2, 12, true);
}

TEST(Model, AbsentObjectsDoNotAffectPresentOutputs) {
  nets::Model m(tiny(nets::Variant::kAttention), 16);
  const int B = 3, N = m.cfg.max_objects, P = m.cfg.patch * m.cfg.patch;
  Inputs in = make_inputs(m.cfg, B, 17);
  nets::QOut q = nets::forward(m, in.batch(B));
  std::vector<float> qi(q.q_int, q.q_int + B * N * 8), qn(q.q_nav, q.q_nav + B * 8);
  for (int r = 0; r < B * N; ++r)
    if (in.mask[r] == 0.0f)
      for (int k = 0; k < P; ++k) in.patches[r * P + k] = 0.5f;  // change absent patches
  q = nets::forward(m, in.batch(B));
  for (int r = 0; r < B * N; ++r) {
    if (in.mask[r] == 0.0f) continue;
    for (int a = 0; a < 8; ++a) EXPECT_EQ(q.q_int[r * 8 + a], qi[r * 8 + a]);
  }
  for (int i = 0; i < B * 8; ++i) EXPECT_EQ(q.q_nav[i], qn[i]);
}

TEST(Model, EncodeObjectsMatchesTheTapeAndLeavesItIntact) {
  nets::Model m(tiny(nets::Variant::kAttention), 18);
  const int B = 2, BN = B * m.cfg.max_objects;
  Inputs in = make_inputs(m.cfg, B, 19);
  nets::forward(m, in.batch(B));
  std::vector<float> tape_z(nets::z_objects(m), nets::z_objects(m) + BN * m.d_o);
  std::vector<float> z(BN * m.d_o);
  nets::encode_objects(m, in.patches.data(), in.mask.data(), B, z.data());
  EXPECT_EQ(z, tape_z);
  EXPECT_EQ(std::vector<float>(nets::z_objects(m), nets::z_objects(m) + BN * m.d_o), tape_z);
}

TEST(Model, AbsentObjectsAreNotEncodedAndHaveZeroCode) {
  nets::Model m(tiny(nets::Variant::kAttention), 20);
  const int B = 3, N = m.cfg.max_objects;
  Inputs in = make_inputs(m.cfg, B, 21);
  nets::forward(m, in.batch(B));
  EXPECT_EQ(m.tape.n_present, 1 + 2 + 3);  // make_inputs: state b has b + 1 objects
  for (int r = 0; r < B * N; ++r) {
    if (in.mask[r] != 0.0f) continue;
    for (int t = 0; t < m.d_o; ++t) EXPECT_EQ(nets::z_objects(m)[r * m.d_o + t], 0.0f);
  }
  // a state with no object at all still gives finite navigation values
  std::fill(in.mask.begin(), in.mask.end(), 0.0f);
  nets::QOut q = nets::forward(m, in.batch(B));
  EXPECT_EQ(m.tape.n_present, 0);
  for (int i = 0; i < B * 8; ++i) EXPECT_TRUE(std::isfinite(q.q_nav[i]));
  nets::zero_grad(m.params);
  nets::backward(m, in.r_int.data(), in.r_nav.data());
}

// The oracle's category feature is an index: one-hot, so swapping two categories' weight
// columns of the first layer swaps their encodings exactly, and an index outside the table
// (or NaN) encodes as no category at all. The category-only variant ignores the rest.
TEST(Model, OracleCategoryIsOneHot) {
  for (const nets::ObjectInput o :
       {nets::ObjectInput::kOracle, nets::ObjectInput::kOracleCategory}) {
    nets::Model m(tiny(nets::Variant::kAttention, o), 22);
    const int W = nets::oracle_encoded(m.cfg);
    ASSERT_EQ(m.oracle_fc[0].in, W);
    ASSERT_EQ(W, m.cfg.oracle_categories + m.cfg.oracle_features - 1);
    const int B = 2, rows = B * m.cfg.max_objects, F = m.cfg.oracle_features;
    ASSERT_EQ(rows, 8);
    std::vector<float> objects(rows * F);
    engine::Rng rng = engine::Rng::from_seed(23);
    fill_uniform(objects.data(), objects.size(), rng, 0, 1);
    for (int r = 1; r < rows; ++r)  // rows share features 1..13: only the category differs
      std::copy(objects.begin() + 1, objects.begin() + F, objects.begin() + r * F + 1);
    const float cats[8] = {3, 5, 40, -1, std::nanf(""), 3, 3, 3};
    for (int r = 0; r < rows; ++r) objects[r * F] = cats[r];
    auto encode = [&] {
      std::vector<float> z(rows * m.d_o);
      nets::encode_objects(m, objects.data(), /*mask=*/nullptr, B, z.data());
      return z;
    };
    const std::vector<float> z = encode();
    auto row = [&](const std::vector<float>& v, int r) {
      return std::vector<float>(v.begin() + r * m.d_o, v.begin() + (r + 1) * m.d_o);
    };
    EXPECT_NE(row(z, 0), row(z, 1));
    EXPECT_EQ(row(z, 2), row(z, 3));  // out of the table: no category
    EXPECT_EQ(row(z, 2), row(z, 4));  // NaN: no category, and no NaN downstream
    for (float v : z) EXPECT_TRUE(std::isfinite(v));
    float* w = nets::value(m.params, m.oracle_fc[0].w);  // [out, in]
    for (int i = 0; i < m.oracle_fc[0].out; ++i) std::swap(w[i * W + 3], w[i * W + 5]);
    const std::vector<float> swapped = encode();
    EXPECT_EQ(row(swapped, 0), row(z, 1));
    EXPECT_EQ(row(swapped, 1), row(z, 0));
    // the other features matter to the full oracle only
    objects[0 * F + 4] += 1.0f;
    EXPECT_EQ(row(encode(), 0) == row(swapped, 0), o == nets::ObjectInput::kOracleCategory);
  }
}

TEST(Model, BatchOutsideCapacityIsRefused) {
  nets::Model m(tiny(nets::Variant::kAttention), 1);
  Inputs in = make_inputs(m.cfg, 3, 1);
  EXPECT_THROW(nets::forward(m, in.batch(4)), std::invalid_argument);
  EXPECT_THROW(nets::forward(m, in.batch(0)), std::invalid_argument);
  EXPECT_THROW(nets::config_by_name("huge"), std::invalid_argument);
}

// One training update as the agent will run it.
void update(nets::Model& m, const Inputs& in, int B, nets::AdamState& s) {
  nets::forward(m, in.batch(B));
  nets::zero_grad(m.params);
  nets::backward(m, in.r_int.data(), in.r_nav.data());
  nets::clip_grad_norm(m.params, 0.076f);
  nets::AdamConfig cfg;
  cfg.lr = 1e-3f;
  nets::adam_step(m.params, s, cfg);
}

TEST(Model, SameSeedGivesBitIdenticalParametersAfterUpdates) {
  nets::ModelConfig c = nets::compact_config();
  c.max_batch = 4;
  nets::Model a(c, 5), b(c, 5), other(c, 6);
  EXPECT_EQ(nets::hash_all(a.params), nets::hash_all(b.params));
  EXPECT_NE(nets::hash_values(a.params), nets::hash_values(other.params));
  nets::AdamState sa, sb;
  for (int step = 0; step < 3; ++step) {
    Inputs in = make_inputs(c, 4, 100 + step);
    update(a, in, 4, sa);
    update(b, in, 4, sb);
  }
  EXPECT_EQ(nets::hash_all(a.params), nets::hash_all(b.params));
  EXPECT_NE(nets::hash_values(a.params), nets::hash_values(other.params));
}

TEST(Model, UpdateMakesNoHeapAllocationsAndScratchHighWaterIsStable) {
  nets::ModelConfig c = nets::compact_config();
  c.max_batch = 8;
  nets::Model m(c, 7);
  Inputs in = make_inputs(c, 8, 8);
  nets::AdamState s;
  update(m, in, 8, s);  // warm-up
  const std::size_t hw = m.scratch.high_water();
  EXPECT_LT(hw, m.scratch.capacity());
  arena::AllocGuard guard;
  for (int i = 0; i < 3; ++i) update(m, in, 8, s);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(m.scratch.high_water(), hw);
}

TEST(Model, PaperPresetParameterCountFollowsTheTable) {
  nets::Model m(nets::paper_config(), 1);
  // ego: conv 8x8x1x32+32, 4x4x32x64+64, 3x3x64x64+64, fc 3136x512+512;
  // obj (32x32 patches, pad 1): 4x4x1x32+32, 4x4x32x64+64, 4x4x64x64+64, fc 1024x512+512;
  // loc 6x256+256, 256x256+256; attention 3 x (512x64+64) + 768x64+64;
  // Q_int 1792x256+256, 256x256+256, 256x8+8; Q_nav 1280x256+256, 256x256+256, 256x8+8.
  const std::size_t expect = (2048 + 32) + (32768 + 64) + (36864 + 64) + (1605632 + 512) +
                             (512 + 32) + (32768 + 64) + (65536 + 64) + (524288 + 512) +
                             (1536 + 256) + (65536 + 256) + 3 * (32768 + 64) + (49152 + 64) +
                             (458752 + 256) + (65536 + 256) + (2048 + 8) + (327680 + 256) +
                             (65536 + 256) + (2048 + 8);
  std::size_t count = 0;
  for (const nets::ParamInfo& t : m.params.tensors) count += t.ref.size;
  EXPECT_EQ(count, expect);
  EXPECT_EQ(m.d_int_in, 1792);
  EXPECT_EQ(m.d_nav_in, 1280);
  EXPECT_EQ(m.ego_fc.in, 3136);
  EXPECT_EQ(m.obj_fc.in, 1024);
}

TEST(Model, PaperPresetWith64PixelPatchesFlattensTo4096) {
  nets::ModelConfig c = nets::paper_config();
  c.patch = 64;
  c.max_batch = 1;
  nets::Model m(c, 1);
  EXPECT_EQ(m.obj_fc.in, 4096);
}

TEST(Model, NoAttentionVariantUsesTheTableWidths) {
  nets::ModelConfig c = nets::paper_config();
  c.variant = nets::Variant::kNoAttention;
  c.max_batch = 1;
  nets::Model m(c, 1);
  EXPECT_EQ(m.d_int_in, 1280);  // table: Q_int MLP(1280-...)
  EXPECT_EQ(m.d_nav_in, 768);   // table: Q_nav MLP(768-...)
}

}  // namespace
