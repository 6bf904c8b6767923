#include "agent/metrics.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "agent/serialize.h"
#include "engine/binary_io.h"

namespace agent {
namespace {

// The message of the FormatError that parsing throws ("" when it is accepted).
template <class F>
std::string refusal(F&& parse) {
  try {
    parse();
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(Metrics, ReadsWhatTheWriterWrites) {
  MetricsRow a, b;
  a.step = 500;
  a.eval_episodes = 1;
  a.train_episodes = 1;
  b.step = 1000;
  b.eval_success = 0.5;
  b.eval_episodes = 2;
  b.train_episodes = 2;
  b.train_successes = 1;
  const std::string text = metrics_header() + format_row(a) + format_row(b);
  std::vector<std::string> lines;
  const std::vector<MetricsRow> rows = parse_metrics("metrics.csv", text, true, &lines);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].step, 1000u);
  EXPECT_DOUBLE_EQ(rows[1].eval_success, 0.5);
  EXPECT_EQ(rows[1].train_successes, 1u);
  EXPECT_EQ(lines[0] + "\n", format_row(a));
}

TEST(Metrics, DamagedRowsAreRefusedNamingLineAndField) {
  const std::string h = metrics_header();
  const std::string ok = "500,0.0,-20.0,1,1,0,76,0.6,0.01,58.2,279.9\n";
  struct Case {
    std::string text, want;
  };
  const Case cases[] = {
      {"", "metrics.csv:1: no header"},
      {ok, "metrics.csv:1: unknown header"},
      {h + "500,0.0,-20.0\n", "metrics.csv:2: 3 fields, the header has 11"},
      {h + "nan,0.0,-20.0,1,1,0,76,0.6,0.01,58.2,279.9\n", "metrics.csv:2: field 'step'"},
      {h + "-5,0.0,-20.0,1,1,0,76,0.6,0.01,58.2,279.9\n", "metrics.csv:2: field 'step'"},
      {h + ok + ok, "metrics.csv:3: field 'step': 500 does not follow step 500"},
      {h + "500,1.5,-20.0,1,1,0,76,0.6,0.01,58.2,279.9\n", "metrics.csv:2: field 'eval_success'"},
      {h + "500,0.0,inf,1,1,0,76,0.6,0.01,58.2,279.9\n", "metrics.csv:2: field 'eval_return'"},
      {h + "500,0.0,-20.0,1,1,2,76,0.6,0.01,58.2,279.9\n", "field 'train_successes'"},
      {h + "500,0.0,-20.0,1,1,0,76,0.6,0.01,58.2,nan\n", "field 'steps_per_sec'"},
      {h + "500,0.0,-20" + '\0' + ".0,1,1,0,76,0.6,0.01,58.2,279.9\n", "metrics.csv:2: NUL byte"},
      {h + "500,0.0,-20.0,1,1,0,76,0.6,0.01,58.2,27\xc3\n", "metrics.csv:2: not UTF-8"},
      {h + std::string(1 << 20, '1') + "\n", "metrics.csv:2: line longer"},
      {h + "500,0.0,-20.0,1,1,0,76,0.6,0.01,58.2,279", "metrics.csv:2: last line has no newline"},
  };
  for (const Case& c : cases) {
    const std::string msg = refusal([&] { parse_metrics("metrics.csv", c.text); });
    EXPECT_NE(msg.find(c.want), std::string::npos) << "got: " << msg << "\nwant: " << c.want;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
  // a run appending rows needs exactly its own columns
  EXPECT_NE(refusal([&] {
              parse_metrics("metrics.csv",
                            "step,eval_success,eval_return,eval_episodes,"
                            "train_episodes,train_successes\n",
                            true);
            }),
            "");
}

// resume and slim: a damaged metrics.csv (or a symlink to /dev/zero) is refused before
// anything is appended to or copied from it, and the file is left as it was
TEST(Metrics, TruncateRefusesDamageAndKeepsTheFile) {
  const std::string dir = ::testing::TempDir() + "loadkit_metrics_test/";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "metrics.csv";
  MetricsRow a;
  a.step = 500;
  MetricsRow b = a;
  b.step = 1000;
  engine::write_file_atomic(path, metrics_header() + format_row(a) + format_row(b));
  truncate_metrics(path, 700);
  EXPECT_EQ(read_metrics(path).size(), 1u);
  const std::string damaged = metrics_header() + "500,0.5,-2,1,1,0,0,0,0,0,nan\n";
  engine::write_file_atomic(path, damaged);
  EXPECT_NE(
      refusal([&] { truncate_metrics(path, 700); }).find("metrics.csv:2: field 'steps_per_sec'"),
      std::string::npos);
  std::ifstream f(path);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(f), {}), damaged);
  std::filesystem::remove(path);
  std::filesystem::create_symlink("/dev/zero", path);
  EXPECT_NE(refusal([&] { truncate_metrics(path, 700); }).find("not a regular file"),
            std::string::npos);
  EXPECT_NE(refusal([&] { copy_metrics(path, dir + "copy.csv", 700); }), "");
  EXPECT_FALSE(std::filesystem::exists(dir + "copy.csv"));
}

}  // namespace
}  // namespace agent
