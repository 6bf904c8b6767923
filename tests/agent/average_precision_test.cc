// agent/average_precision: hand-computed values and a cross-check against scikit-learn.
#include "agent/average_precision.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "engine/rng.h"

namespace {

TEST(AveragePrecision, SklearnDocExample) {
  // sklearn's docstring: y_true [0,0,1,1], scores [0.1,0.4,0.35,0.8] -> 0.8333...
  const float s[] = {0.1f, 0.4f, 0.35f, 0.8f};
  const std::uint8_t y[] = {0, 0, 1, 1};
  // ranks: 0.8(+) P=1 R=.5; 0.4(-); 0.35(+) P=2/3 R=1 -> .5*1 + .5*2/3
  EXPECT_NEAR(agent::average_precision(s, y, 4), 0.5 + 0.5 * 2.0 / 3.0, 1e-15);
}

TEST(AveragePrecision, TiesFormOneOperatingPoint) {
  // three tied at 0.5 (two positives) then a negative: one point P=2/3 R=1.
  const float s[] = {0.5f, 0.5f, 0.5f, 0.1f};
  const std::uint8_t y[] = {1, 0, 1, 0};
  EXPECT_NEAR(agent::average_precision(s, y, 4), 2.0 / 3.0, 1e-15);
  // a tie-unaware ranking that put the positives first would give 1.0
  const std::uint8_t y2[] = {0, 1, 1, 0};
  EXPECT_NEAR(agent::average_precision(s, y2, 4), 2.0 / 3.0, 1e-15);
}

TEST(AveragePrecision, PerfectAndNoPositives) {
  const float s[] = {0.9f, 0.8f, 0.2f, 0.1f};
  const std::uint8_t y[] = {1, 1, 0, 0};
  EXPECT_DOUBLE_EQ(agent::average_precision(s, y, 4), 1.0);
  const std::uint8_t none[] = {0, 0, 0, 0};
  EXPECT_DOUBLE_EQ(agent::average_precision(s, none, 4), 0.0);  // as sklearn
  EXPECT_DOUBLE_EQ(agent::average_precision(s, y, 0), 0.0);
}

TEST(AveragePrecision, MeanSkipsOrKeepsEmptyColumns) {
  // [n=3, C=2]: column 0 perfect, column 1 without positives
  const float s[] = {0.9f, 0.1f, 0.5f, 0.2f, 0.1f, 0.3f};
  const std::uint8_t y[] = {1, 0, 0, 0, 0, 0};
  double per[2];
  agent::MeanAp keep = agent::mean_average_precision(s, y, 3, 2, agent::EmptyColumns::kKeep, per);
  EXPECT_DOUBLE_EQ(keep.map, 0.5);
  EXPECT_EQ(keep.columns, 2);
  EXPECT_DOUBLE_EQ(keep.se, 0.5);  // s.d. of {1,0} = sqrt(.5), / sqrt(2)
  agent::MeanAp skip = agent::mean_average_precision(s, y, 3, 2, agent::EmptyColumns::kSkip, per);
  EXPECT_DOUBLE_EQ(skip.map, 1.0);
  EXPECT_EQ(skip.columns, 1);
  EXPECT_DOUBLE_EQ(per[1], -1.0);
}

struct Case {
  int n, C;
  std::vector<float> s;
  std::vector<std::uint8_t> y;
};

// Fixed cases from a fixed seed: scores quantized to few levels so that ties are common,
// label rates from 0 (empty column) to 1, and one all-positive column.
std::vector<Case> make_cases() {
  std::vector<Case> cases;
  engine::Rng rng = engine::Rng::from_seed(2024);
  const int shapes[][3] = {{4, 1, 0},   {10, 3, 4},     {50, 6, 8}, {200, 2, 3},
                           {97, 31, 5}, {500, 4, 1000}, {33, 5, 2}};
  for (const auto& sh : shapes) {
    Case c{sh[0], sh[1], {}, {}};
    const int levels = sh[2];
    for (int i = 0; i < c.n; ++i)
      for (int j = 0; j < c.C; ++j) {
        float v = rng.uniform01f();
        if (levels > 0) v = static_cast<float>(rng.below(levels)) / static_cast<float>(levels);
        c.s.push_back(j == 1 && c.C > 2 ? -3.0f * v : v);  // negative scores too
        const float rate = c.C == 1 ? 0.5f : static_cast<float>(j) / static_cast<float>(c.C);
        std::uint8_t lab = rng.uniform01f() < rate ? 1 : 0;
        if (j == c.C - 1 && c.C == 5) lab = 1;  // an all-positive column
        c.y.push_back(lab);
      }
    cases.push_back(std::move(c));
  }
  return cases;
}

TEST(AveragePrecision, SklearnCrossCheck) {
  const std::string script =
      std::string(LOADKIT_SOURCE_DIR) + "/tests/agent/sklearn/average_precision_check.py";
  const std::string dir = std::string(LOADKIT_BINARY_DIR) + "/tests";
  const std::string in = dir + "/ap_cases.txt", out = dir + "/ap_sklearn.txt";
  const std::vector<Case> cases = make_cases();
  {
    std::FILE* f = std::fopen(in.c_str(), "w");
    ASSERT_NE(f, nullptr) << in;
    std::fprintf(f, "cases %zu\n", cases.size());
    for (const Case& c : cases) {
      std::fprintf(f, "case %d %d\n", c.n, c.C);
      for (float v : c.s) std::fprintf(f, "%.9g\n", static_cast<double>(v));
      for (std::uint8_t v : c.y) std::fprintf(f, "%d\n", v);
    }
    std::fclose(f);
  }
  std::remove(out.c_str());
  const std::string cmd = "/usr/bin/python3 " + script + " " + in + " " + out;
  const int rc = std::system(cmd.c_str());
  if (rc != 0 && WIFEXITED(rc) && WEXITSTATUS(rc) == 77)
    GTEST_SKIP() << "sklearn not importable by /usr/bin/python3 (install python3-sklearn)";
  if (rc != 0 && WIFEXITED(rc) && WEXITSTATUS(rc) == 127)
    GTEST_SKIP() << "/usr/bin/python3 not found";
  ASSERT_EQ(rc, 0) << cmd;
  std::FILE* f = std::fopen(out.c_str(), "r");
  ASSERT_NE(f, nullptr) << out;
  int checked = 0;
  for (const Case& c : cases) {
    double want_macro = 0;
    ASSERT_EQ(std::fscanf(f, "%lf", &want_macro), 1);
    std::vector<double> per(static_cast<std::size_t>(c.C));
    const agent::MeanAp got = agent::mean_average_precision(c.s.data(), c.y.data(), c.n, c.C,
                                                            agent::EmptyColumns::kKeep, per.data());
    EXPECT_NEAR(got.map, want_macro, 1e-12) << "case n=" << c.n << " C=" << c.C;
    for (int j = 0; j < c.C; ++j) {
      double want = 0;
      ASSERT_EQ(std::fscanf(f, "%lf", &want), 1);
      EXPECT_NEAR(per[j], want, 1e-12) << "case n=" << c.n << " C=" << c.C << " column " << j;
      ++checked;
    }
  }
  std::fclose(f);
  EXPECT_EQ(checked, 1 + 3 + 6 + 2 + 31 + 4 + 5);
}

}  // namespace
