#include "nets/checkpoint.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "engine/hash.h"
#include "nets/models.h"
#include "tests/nets/grad_check.h"

namespace {

// One file per test case: ctest runs the cases of this binary in parallel processes.
std::string tmp_path(const char* name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return std::string(LOADKIT_BINARY_DIR) + "/nets_ckpt_" + (info ? info->name() : "") + "_" + name +
         ".bin";
}

std::vector<char> slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(f), {});
}
void dump(const std::string& p, const std::vector<char>& d) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(d.data(), static_cast<std::streamsize>(d.size()));
}

nets::ModelConfig cfg() {
  nets::ModelConfig c = nets::compact_config();
  c.objects = nets::ObjectInput::kOracle;
  c.max_batch = 2;
  return c;
}

struct Learner {
  nets::Model online{cfg(), 1}, target{cfg(), 1};
  nets::AdamState adam;
  engine::Rng rng = engine::Rng::from_seed(9);
  nets::CheckpointView view() {
    nets::CheckpointView v;
    v.config_hash = nets::hash_config(online.cfg);
    v.sets.push_back({"online", &online.params, &adam});
    v.sets.push_back({"target", &target.params, nullptr});
    v.rngs.push_back(&rng);
    return v;
  }
  void train_a_little() {
    engine::Rng r = engine::Rng::from_seed(3);
    for (int step = 0; step < 2; ++step) {
      for (std::size_t i = 0; i < online.params.total; ++i) online.params.g[i] = r.uniformf(-1, 1);
      nets::adam_step(online.params, adam, nets::AdamConfig{});
      nets::soft_update(target.params, online.params, 0.1f);
      rng.next_u64();
    }
  }
};

TEST(Checkpoint, RoundTripIsBitExact) {
  Learner a;
  a.train_a_little();
  nets::CheckpointView va = a.view();
  va.counters = {1234, 56, 7};
  const std::string path = tmp_path("roundtrip");
  nets::save_checkpoint(path, va);
  EXPECT_FALSE(std::ifstream(path + ".tmp").good());  // renamed away

  Learner b;  // fresh: different moments, step, rng
  nets::CheckpointView vb = b.view();
  nets::load_checkpoint(path, vb);
  EXPECT_EQ(nets::hash_values(a.online.params), nets::hash_values(b.online.params));
  EXPECT_EQ(std::vector<float>(a.online.params.m, a.online.params.m + a.online.params.total),
            std::vector<float>(b.online.params.m, b.online.params.m + b.online.params.total));
  EXPECT_EQ(std::vector<float>(a.online.params.v, a.online.params.v + a.online.params.total),
            std::vector<float>(b.online.params.v, b.online.params.v + b.online.params.total));
  EXPECT_EQ(nets::hash_values(a.target.params), nets::hash_values(b.target.params));
  EXPECT_EQ(b.adam.step, 2u);
  EXPECT_EQ(b.adam.beta1_pow, a.adam.beta1_pow);
  EXPECT_EQ(b.rng.next_u64(), a.rng.next_u64());
  EXPECT_EQ(vb.counters.env_steps, 1234u);
  EXPECT_EQ(vb.counters.episodes, 7u);
  // continuing from the loaded state matches continuing from the original
  a.train_a_little();
  b.train_a_little();
  EXPECT_EQ(nets::hash_all(a.online.params), nets::hash_all(b.online.params));
}

class BadFile : public ::testing::Test {
 protected:
  void SetUp() override {
    Learner a;
    a.train_a_little();
    nets::CheckpointView v = a.view();
    path_ = tmp_path("bad");
    nets::save_checkpoint(path_, v);
    good_ = slurp(path_);
  }
  // Loads into a fresh learner; expects a refusal mentioning `what`, and no change.
  void expect_refused(const char* what) {
    Learner b;
    const std::uint64_t before = nets::hash_all(b.online.params);
    nets::CheckpointView v = b.view();
    try {
      nets::load_checkpoint(path_, v);
      ADD_FAILURE() << "loaded a bad file";
    } catch (const nets::CheckpointError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line";
    }
    EXPECT_EQ(nets::hash_all(b.online.params), before);
  }
  std::string path_;
  std::vector<char> good_;
};

TEST_F(BadFile, TruncatedIsRefused) {
  for (std::size_t keep : {std::size_t{0}, std::size_t{5}, std::size_t{40}, good_.size() - 1}) {
    dump(path_, std::vector<char>(good_.begin(), good_.begin() + keep));
    expect_refused(keep < 8 ? "truncated" : "truncated");
  }
}

TEST_F(BadFile, CorruptedByteIsRefused) {
  std::vector<char> d = good_;
  d[d.size() / 2] ^= 0x10;
  dump(path_, d);
  expect_refused("checksum");
}

TEST_F(BadFile, NotACheckpointIsRefused) {
  dump(path_, std::vector<char>(200, 'x'));
  expect_refused("not a loadkit checkpoint");
  EXPECT_THROW(
      {
        Learner b;
        nets::CheckpointView v = b.view();
        nets::load_checkpoint(tmp_path("does_not_exist"), v);
      },
      nets::CheckpointError);
}

TEST_F(BadFile, FingerprintMismatchIsRefused) {
  // rewrite the stored fingerprint (header offset 24) and fix up the checksum, as a file
  // from another build would look
  std::vector<char> d = good_;
  d[24] ^= 0x01;
  const std::uint64_t sum = engine::hash_bytes(d.data(), d.size() - 8);
  std::memcpy(d.data() + d.size() - 8, &sum, 8);
  dump(path_, d);
  expect_refused("different build");
}

TEST_F(BadFile, OtherArchitectureIsRefused) {
  nets::ModelConfig c = cfg();
  c.q_hidden = 64;
  nets::Model other(c, 1), other_t(c, 1);
  nets::AdamState adam;
  engine::Rng rng = engine::Rng::from_seed(1);
  nets::CheckpointView v;
  v.config_hash = nets::hash_config(c);
  v.sets.push_back({"online", &other.params, &adam});
  v.sets.push_back({"target", &other_t.params, nullptr});
  v.rngs.push_back(&rng);
  EXPECT_THROW(nets::load_checkpoint(path_, v), nets::CheckpointError);
  v.config_hash = nets::hash_config(cfg());  // even with a matching config hash
  EXPECT_THROW(nets::load_checkpoint(path_, v), nets::CheckpointError);
}

}  // namespace
