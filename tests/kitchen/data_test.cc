// kitchen/data: the field list drives hash and diff; determinism of whole episodes.
#include "kitchen/data.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "kitchen/scenarios.h"
#include "kitchen/step.h"

namespace kitchen {
namespace {

TEST(Data, HashCoversEveryFieldAndDiffNamesIt) {
  const Model m = build_model(TaskId::CookPotato, {});
  Data a;
  reset_at_spawn(m, a, 3, 10);
  Data b = a;
  EXPECT_EQ(hash(a), hash(b));
  EXPECT_EQ(diff_fields(a, b, [](const char*, int) {}), 0);
  b.pose[12].p.y += 1e-6f;
  EXPECT_NE(hash(a), hash(b));
  char buf[64];
  EXPECT_STREQ(first_difference(a, b, buf, sizeof buf), "pose[12]");
  b = a;
  b.rng.s[2] ^= 1;  // the RNG is part of the state
  EXPECT_NE(hash(a), hash(b));
  EXPECT_STREQ(first_difference(a, b, buf, sizeof buf), "rng");
  b = a;
  b.visible.push_back(3);
  b.cold_steps[kMaxObjects - 1] = 1;  // unused slots are covered too
  std::vector<std::string> seen;
  EXPECT_EQ(diff_fields(a, b, [&](const char* f, int i) { seen.push_back(f + std::to_string(i)); }),
            2);
  EXPECT_EQ(seen, (std::vector<std::string>{"cold_steps" + std::to_string(kMaxObjects - 1),
                                            "visible-1"}));
}

// Same seed + same actions => the same hash after every step; another seed diverges.
TEST(Determinism, SameSeedSameActionsSameHashEveryStep) {
  for (int t = 0; t < kNumTasks; ++t) {
    const Model m = build_model(static_cast<TaskId>(t), {});
    static Data a, b;
    RandomPolicy pa = RandomPolicy::from_seed(99), pb = RandomPolicy::from_seed(99);
    reset(m, a, pa.next_episode_seed());
    reset(m, b, pb.next_episode_seed());
    for (int k = 0; k < 3000; ++k) {
      random_step(m, a, pa);
      random_step(m, b, pb);
      char buf[64];
      ASSERT_EQ(hash(a), hash(b)) << task_slug(m.task) << " step " << k << " first diff "
                                  << first_difference(a, b, buf, sizeof buf);
    }
  }
}

TEST(Determinism, DifferentSeedDiverges) {
  const Model m = build_model(TaskId::SliceBread, {});
  Data a, b;
  reset(m, a, 1);
  reset(m, b, 2);
  EXPECT_NE(hash(a), hash(b));
  // identical spawn, different seed: the RNG differs, so the states do
  reset_at_spawn(m, a, 1, 7);
  reset_at_spawn(m, b, 2, 7);
  EXPECT_NE(hash(a), hash(b));
  char buf[64];
  EXPECT_STREQ(first_difference(a, b, buf, sizeof buf), "rng");
}

// Golden hash of a fixed scripted episode. Regenerate (only for an intentional rule or
// layout change) with: build-kitchen/tests/kitchen_tests --gtest_filter=Determinism.Golden*
// and copy the printed value here.
TEST(Determinism, GoldenHashOfAFixedEpisode) {
  const Model m = build_model(TaskId::MakeSalad, {});
  Data d;
  RandomPolicy pol = RandomPolicy::from_seed(2024);
  reset(m, d, pol.next_episode_seed());
  for (int k = 0; k < 2000; ++k) random_step(m, d, pol);
  const std::uint64_t h = hash(d);
  std::printf("golden make-salad hash: 0x%016llxull\n", static_cast<unsigned long long>(h));
  EXPECT_EQ(h, 0x31adb0412c2a2f42ull);
}

}  // namespace
}  // namespace kitchen
