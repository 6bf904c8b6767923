// Golden regressions (Box2D/Jolt style): committed hashes of 1,000 random-policy steps on
// every task for seeds 1..3 — the final kitchen Data hash, the hash of the observation of
// that final state, and a digest of all 1,000 per-step Data hashes, in every layout. Any
// change in the kitchen's dynamics, its RNG use, the random policy or the renderer changes
// them. Layout 1's file is the one from before layouts were numbered: its runs replay as
// they ran.
//
// GOLDEN VALUES: tests/kitchen/golden/random_policy_layout{1,2}.txt. When a change is
// intentional, regenerate with scripts/regen_golden.sh (it runs this test with
// LOADKIT_REGEN_GOLDEN=1, which rewrites the files) and commit them with the change.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "engine/fingerprint.h"
#include "engine/hash.h"
#include "kitchen/observation.h"
#include "kitchen/render.h"
#include "kitchen/trace.h"

namespace kitchen {
namespace {

constexpr int kGoldenSteps = 1000;  // the 1,000 random-policy steps
constexpr int kGoldenSeeds = 3;     // seeds 1..3

struct Golden {
  std::uint64_t data = 0, obs = 0, digest = 0;
};

std::string golden_path(int layout) {
  return std::string(LOADKIT_SOURCE_DIR) + "/tests/kitchen/golden/random_policy_layout" +
         std::to_string(layout) + ".txt";
}

// Steps without rendering (Geometric visibility: the observation does not feed back into
// the dynamics), then renders the final state once.
Golden run(TaskId task, std::uint64_t seed, int layout = kLatestLayout) {
  KitchenConfig cfg;
  cfg.layout = layout;
  TraceHeader h = trace_header(task, cfg, seed);
  h.observe = 0;
  const Trace t = record_random(h, kGoldenSteps);
  Golden g;
  g.data = t.steps.back().data_hash;
  engine::Hasher digest;
  for (const TraceStep& s : t.steps) digest.add_pod(s.data_hash);
  g.digest = digest.finish();
  auto sim = make_trace_sim(h);
  for (std::size_t k = 0; k <= t.steps.size(); ++k) apply_delta(t, k, sim->d);
  renderer_init(sim->renderer, sim->model);
  observe(sim->model, sim->d, sim->renderer, sim->obs);
  g.obs = observation_hash(sim->obs);
  return g;
}

std::string key(TaskId task, int seed) {
  return std::string(task_slug(task)) + " " + std::to_string(seed);
}

void check_golden(int layout) {
  std::map<std::string, Golden> got;
  for (int ti = 0; ti < kNumTasks; ++ti)
    for (int seed = 1; seed <= kGoldenSeeds; ++seed)
      got[key(static_cast<TaskId>(ti), seed)] = run(static_cast<TaskId>(ti), seed, layout);

  if (std::getenv("LOADKIT_REGEN_GOLDEN") != nullptr) {
    const std::string path = golden_path(layout), tmp = path + ".tmp";
    {
      std::ofstream f(tmp);
      f << "# task seed final_data_hash final_obs_hash step_hash_digest (1000 random-policy "
           "steps)\n# regenerate: scripts/regen_golden.sh\n";
      for (int ti = 0; ti < kNumTasks; ++ti)
        for (int seed = 1; seed <= kGoldenSeeds; ++seed) {
          const Golden& g = got[key(static_cast<TaskId>(ti), seed)];
          f << key(static_cast<TaskId>(ti), seed) << " " << engine::hex64(g.data) << " "
            << engine::hex64(g.obs) << " " << engine::hex64(g.digest) << "\n";
        }
    }
    std::filesystem::rename(tmp, path);
    GTEST_SKIP() << "regenerated " << path;
  }

  std::ifstream f(golden_path(layout));
  ASSERT_TRUE(f) << "missing " << golden_path(layout) << ": run scripts/regen_golden.sh";
  std::map<std::string, Golden> want;
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string task, seed, d, o, g;
    in >> task >> seed >> d >> o >> g;
    want[task + " " + seed] = Golden{std::stoull(d, nullptr, 16), std::stoull(o, nullptr, 16),
                                     std::stoull(g, nullptr, 16)};
  }
  ASSERT_EQ(want.size(), got.size()) << "golden file incomplete: run scripts/regen_golden.sh";
  const char* how =
      " (if this change is intentional, regenerate with scripts/regen_golden.sh and commit "
      "tests/kitchen/golden/)";
  for (const auto& [k, g] : got) {
    ASSERT_TRUE(want.count(k)) << "no golden entry for " << k << how;
    const Golden& w = want[k];
    EXPECT_EQ(engine::hex64(g.digest), engine::hex64(w.digest))
        << k << " layout " << layout << ": step hashes" << how;
    EXPECT_EQ(engine::hex64(g.data), engine::hex64(w.data)) << k << ": final Data hash" << how;
    EXPECT_EQ(engine::hex64(g.obs), engine::hex64(w.obs)) << k << ": final observation" << how;
  }
}

TEST(Golden, RandomPolicyThousandStepsEveryTaskSeeds1To3) {
  for (int layout = kFirstLayout; layout <= kLatestLayout; ++layout) {
    SCOPED_TRACE("layout " + std::to_string(layout));
    check_golden(layout);
  }
}

// The golden runs are deterministic within one binary (the first tier).
TEST(Golden, SameRunTwiceGivesTheSameHashes) {
  const Golden a = run(TaskId::MakeSalad, 2), b = run(TaskId::MakeSalad, 2);
  EXPECT_EQ(a.data, b.data);
  EXPECT_EQ(a.obs, b.obs);
  EXPECT_EQ(a.digest, b.digest);
  const Golden c = run(TaskId::MakeSalad, 3);
  EXPECT_NE(a.digest, c.digest);
}

}  // namespace
}  // namespace kitchen
