// agent/probe: split, gradients, learning a separable code, zero allocations, determinism,
// and the small end-to-end run (dataset -> seeded encoder -> probe).
#include "agent/probe.h"

#include <gtest/gtest.h>

#include <set>

#include "agent/serialize.h"
#include "agent/train.h"
#include "arena/alloc_counter.h"
#include "engine/json.h"
#include "engine/rng.h"
#include "tests/agent/tiny_config.h"

namespace agent {
namespace {

// A synthetic dataset: 3 objects per frame with random labels; codes are built by the tests.
Dataset synthetic(int frames, std::uint64_t seed) {
  Dataset ds;
  ds.patch_size = 32;
  engine::Rng rng = engine::Rng::from_seed(seed);
  for (int f = 0; f < frames; ++f) {
    Frame fr{};
    fr.first_object = static_cast<std::uint32_t>(ds.objects.size());
    fr.num_objects = 3;
    ds.frames.push_back(fr);
    for (int k = 0; k < 3; ++k) {
      ObjectSample o{};
      o.category = static_cast<std::uint8_t>(rng.below(8));  // 8 of the 31 classes occur
      o.props = static_cast<std::uint8_t>(rng.below(64));
      o.contain = static_cast<std::uint8_t>(rng.below(4));
      ds.objects.push_back(o);
    }
  }
  ds.patches.assign(ds.objects.size() * 32 * 32, 0);
  return ds;
}

// codes [objects, d]: the labels written into the first dimensions (scaled by `signal`)
// plus uniform noise
std::vector<float> codes(const Dataset& ds, int d, float signal, std::uint64_t seed) {
  if (d < 16) throw std::invalid_argument("codes: d must be >= 16");
  engine::Rng rng = engine::Rng::from_seed(seed);
  std::vector<float> z(ds.objects.size() * d);
  for (std::size_t i = 0; i < ds.objects.size(); ++i) {
    const ObjectSample& o = ds.objects[i];
    float* r = &z[i * d];
    for (int j = 0; j < d; ++j) r[j] = rng.uniformf(-1.0f, 1.0f);
    r[o.category] += signal;  // dims 0..7: category one-hot
    for (int b = 0; b < kNumProperties; ++b) r[8 + b] += signal * ((o.props >> b) & 1);
    for (int b = 0; b < kNumContainment; ++b) r[14 + b] += signal * ((o.contain >> b) & 1);
  }
  return z;
}

TEST(Probe, SplitIsDeterministicDisjointAndByFrame) {
  const Dataset ds = synthetic(100, 1);
  std::vector<int> tr, te, tr2, te2;
  split_objects(ds, 7, 0.8f, &tr, &te);
  split_objects(ds, 7, 0.8f, &tr2, &te2);
  EXPECT_EQ(tr, tr2);
  EXPECT_EQ(te, te2);
  EXPECT_EQ(tr.size(), 80u * 3);
  EXPECT_EQ(te.size(), 20u * 3);
  std::set<int> all(tr.begin(), tr.end());
  for (int i : te) EXPECT_TRUE(all.insert(i).second);
  EXPECT_EQ(all.size(), ds.objects.size());
  // the three objects of a frame are on the same side
  std::set<int> train_set(tr.begin(), tr.end());
  for (const Frame& f : ds.frames)
    for (int k = 1; k < 3; ++k)
      EXPECT_EQ(train_set.count(f.first_object), train_set.count(f.first_object + k));
  split_objects(ds, 8, 0.8f, &tr2, &te2);
  EXPECT_NE(tr, tr2);  // another seed, another split
}

TEST(Probe, GradientsMatchFiniteDifferences) {
  const Dataset ds = synthetic(10, 2);
  const int d = 16;  // codes() writes labels into dims 0..15
  const std::vector<float> z = codes(ds, d, 1.0f, 3);
  std::vector<int> idx;
  for (int i = 0; i < static_cast<int>(ds.objects.size()); ++i) idx.push_back(i);
  for (int set = 0; set < kNumFeatureSets; ++set) {
    LinearProbe p;
    engine::Rng rng = engine::Rng::from_seed(4);
    probe_init(p, set, static_cast<int>(idx.size()), d, ProbeConfig{}, rng, ds.objects, idx);
    const std::vector<float> w0(p.params.w, p.params.w + p.params.total);
    probe_epoch(p, z.data());  // leaves the gradient at w0 in p.params.g
    const std::vector<float> g(p.params.g, p.params.g + p.params.total);
    const float eps = 1e-2f;
    for (std::size_t k = 0; k < p.params.total; k += 3) {
      std::copy(w0.begin(), w0.end(), p.params.w);
      p.params.w[k] += eps;
      const double up = probe_epoch(p, z.data());
      std::copy(w0.begin(), w0.end(), p.params.w);
      p.params.w[k] -= eps;
      const double down = probe_epoch(p, z.data());
      EXPECT_NEAR((up - down) / (2 * eps), g[k], 2e-3) << feature_set_name(set) << " param " << k;
    }
  }
}

TEST(Probe, LearnsASeparableCodeAndNotNoise) {
  const Dataset ds = synthetic(200, 5);
  ProbeConfig c;
  c.epochs = 150;
  c.lr = 1e-2f;
  const ProbeResult good = run_probe_on_codes(codes(ds, 24, 3.0f, 6), 24, ds, c);
  const ProbeResult noise = run_probe_on_codes(codes(ds, 24, 0.0f, 6), 24, ds, c);
  for (int set = 0; set < kNumFeatureSets; ++set) {
    EXPECT_GT(good.sets[set].test.map, 0.95) << feature_set_name(set);
    EXPECT_LT(noise.sets[set].test.map, 0.75) << feature_set_name(set);
    EXPECT_LT(good.sets[set].final_loss, noise.sets[set].final_loss);
  }
  EXPECT_EQ(good.sets[kCategory].test.columns, 8);  // the 23 absent classes are skipped
  EXPECT_EQ(good.sets[kCategory].per_class[20], -1.0);
  EXPECT_EQ(good.sets[kProperties].test.columns, kNumProperties);
  EXPECT_EQ(good.sets[kContainment].test.columns, kNumContainment);
  EXPECT_EQ(good.train_objects + good.test_objects, static_cast<int>(ds.objects.size()));
}

TEST(Probe, EpochMakesNoHeapAllocation) {
  const Dataset ds = synthetic(50, 7);
  const std::vector<float> z = codes(ds, 16, 1.0f, 8);
  std::vector<int> idx;
  for (int i = 0; i < static_cast<int>(ds.objects.size()); ++i) idx.push_back(i);
  for (int set = 0; set < kNumFeatureSets; ++set) {
    LinearProbe p;
    engine::Rng rng = engine::Rng::from_seed(9);
    probe_init(p, set, static_cast<int>(idx.size()), 16, ProbeConfig{}, rng, ds.objects, idx);
    probe_epoch(p, z.data());  // warm-up
    arena::AllocGuard guard;
    for (int e = 0; e < 5; ++e) probe_epoch(p, z.data());
    EXPECT_EQ(guard.allocations(), 0u) << feature_set_name(set);
  }
}

// The ObjectModel-free tiny encoder the end-to-end test probes (seeded, untrained).
nets::ModelConfig tiny_config() {
  nets::ModelConfig c;
  c.preset = "tiny";
  c.ego.convs.push_back({4, 8, 8, 0});
  c.ego.fc_out = 16;
  c.obj.convs.push_back({4, 8, 8, 0});  // 32 -> 4
  c.obj.fc_out = 16;
  c.loc_hidden = 16;
  c.loc_out = 16;
  c.oracle_hidden = 16;
  c.q_hidden = 32;
  c.d_k = 8;
  c.max_batch = 4;
  return c;
}

TEST(Probe, EndToEndSmallDatasetSeededEncoder) {
  DatasetConfig dc;
  dc.seed = 11;
  dc.kitchens = 2;
  dc.stride = 6;
  dc.random_samples = 60;
  const Dataset built = build_dataset(dc);
  const std::string path = std::string(LOADKIT_BINARY_DIR) + "/tests/probe_e2e.lkds";
  save_dataset(path, built);
  const Dataset ds = load_dataset(path);
  nets::Model enc(tiny_config(), 3);
  ProbeConfig c;
  c.epochs = 30;
  const ProbeResult a = run_probe(enc, ds, c);
  const ProbeResult b = run_probe(enc, ds, c);
  EXPECT_GT(a.test_objects, 20);
  for (int set = 0; set < kNumFeatureSets; ++set) {
    const MeanAp& m = a.sets[set].test;
    EXPECT_GT(m.columns, 0) << feature_set_name(set);
    EXPECT_GT(m.map, 0.0);
    EXPECT_LE(m.map, 1.0);
    EXPECT_EQ(m.map, b.sets[set].test.map);  // deterministic to the bit
    EXPECT_EQ(a.sets[set].final_loss, b.sets[set].final_loss);
  }
  // the JSON parses, keeps the values, and escapes what a name holds
  const engine::Json json = engine::Json::parse(probe_json({a}, {"tiny \"seed\" 3\n\\"}));
  EXPECT_EQ(json["probe"][0]["encoder"], "tiny \"seed\" 3\n\\");
  EXPECT_EQ(json["probe"][0]["test_objects"], a.test_objects);
  EXPECT_NEAR(json["probe"][0]["Object-Properties"]["map"].get<double>(), a.sets[1].test.map, 1e-6);
  EXPECT_EQ(json["probe"][0]["Object-Properties"]["per_class"].size(), a.sets[1].per_class.size());
  EXPECT_NE(probe_table({a, b}, {"x", "y"}).find("mean over encoders"), std::string::npos);
  // a 64-pixel dataset cannot feed a 32-pixel encoder
  Dataset wrong = ds;
  wrong.patch_size = 64;
  EXPECT_THROW(run_probe(enc, wrong, c), std::invalid_argument);
}

TEST(Probe, EndToEndTinyTrainedCheckpoint) {
  // a tiny LOAD run (120 steps, as tests/agent/train_test.cc) -> its checkpoint -> the probe
  const std::string dir = ::testing::TempDir() + "loadkit_probe_ckpt";
  std::system(("rm -rf '" + dir + "'").c_str());
  TrainConfig t = agent_test::tiny_train_config("load", dir);
  t.eval_every = 120;
  t.eval_frames = 20;
  train(t);
  LoadedEncoder enc = load_checkpoint_encoder(dir + "/checkpoint.bin");
  EXPECT_EQ(enc.agent, "load");
  EXPECT_EQ(enc.task, "fill-cup");
  // the weights are the trained ones, not a fresh initialisation
  AgentSpec spec;
  ASSERT_TRUE(parse_agent("load", &spec));
  const nets::ModelConfig net = enc.learner->online.cfg;
  Learner fresh(net, spec, learner_config_for(net), t.seed);
  EXPECT_NE(nets::hash_values(enc.learner->online.params), nets::hash_values(fresh.online.params));
  DatasetConfig dc;
  dc.seed = 2;
  dc.kitchens = 1;
  dc.stride = 8;
  dc.random_samples = 40;
  const Dataset ds = build_dataset(dc);
  ProbeConfig c;
  c.epochs = 20;
  const ProbeResult r = run_probe(enc.learner->online, ds, c);
  for (int set = 0; set < kNumFeatureSets; ++set) {
    EXPECT_GT(r.sets[set].test.columns, 0);
    EXPECT_GT(r.sets[set].test.map, 0.0);
    EXPECT_LE(r.sets[set].test.map, 1.0);
  }
  // not a checkpoint, or none at all: one-line FormatError
  const std::string other = std::string(LOADKIT_BINARY_DIR) + "/tests/probe_not_ckpt.lkds";
  save_dataset(other, ds);
  EXPECT_THROW(load_checkpoint_encoder(other), FormatError);
  EXPECT_THROW(load_checkpoint_encoder(dir + "/missing.bin"), FormatError);
}

}  // namespace
}  // namespace agent
