#include "agent/run_text.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <string>

#include "agent/serialize.h"
#include "engine/binary_io.h"

namespace agent {
namespace {

const char* const kConfig =
    "task fill-cup\nagent load\npreset tiny\nseed 3\nsteps 3000\nlr 1.8e-05\n"
    "epsilon 1 -> 0.1 over 0.4 of the steps\nsil_return_bound 0\n";

// The message of the FormatError that parsing `text` throws ("" when it is accepted).
template <class F>
std::string refusal(F&& parse) {
  try {
    parse();
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(RunText, AcceptsWhatTheWriterWrites) {
  const std::vector<ConfigEntry> cfg = parse_config_text("config.txt", kConfig);
  ASSERT_EQ(cfg.size(), 8u);
  EXPECT_EQ(find_config(cfg, "epsilon")->value, "1 -> 0.1 over 0.4 of the steps");
  EXPECT_EQ(find_config(cfg, "seed")->line, 4);
}

// Each damaged config.txt is refused with the file, the line and the field.
TEST(RunText, DamagedConfigIsRefusedNamingLineAndField) {
  struct Case {
    std::string text, want;
  };
  const Case cases[] = {
      {"task nope\nagent load\n", "config.txt:1: field 'task': unknown task 'nope'"},
      {"task fill-cup\nagent loud\n", "config.txt:2: field 'agent': unknown agent"},
      {"task fill-cup\nagent load\nlr nan\n", "config.txt:3: field 'lr': 'nan' is not a finite"},
      {"task fill-cup\nagent load\nlr -1\n", "config.txt:3: field 'lr': '-1' is not positive"},
      {"task fill-cup\nagent load\nseed x7\n", "config.txt:3: field 'seed'"},
      {"task fill-cup\nagent load\nseed 18446744073709551616\n", "config.txt:3: field 'seed'"},
      {"task fill-cup\nagent load\nseed -1\n", "config.txt:3: field 'seed'"},
      {"task fill-cup\nagent load\ntask fill-cup\n", "config.txt:3: duplicate key 'task'"},
      {std::string("task fill-cup\nagent lo") + '\0' + "ad\n", "config.txt:2: NUL byte"},
      {"task fill-cup\nagent load\nseed 3", "config.txt:3: last line has no newline"},
      {"task fill-cup\nagent load\nnote \xff\xfe\n", "config.txt:3: not UTF-8"},
      {"task fill-cup\n" + std::string(5000, 'a') + " b\n", "config.txt:2: line longer"},
      {"task fill-cup\nagent load\nlayout 3\n",
       "config.txt:3: field 'layout': layout 3 does not exist (this build has 1 to 2)"},
      {"task fill-cup\nagent load\nlayout 0\n", "config.txt:3: field 'layout': layout 0 does"},
      {"task fill-cup\nagent load\nlayout two\n", "config.txt:3: field 'layout': unknown layout"},
      {"agent load\n", "config.txt: no 'task' line"},
      {"task fill-cup\nagent\n", "config.txt:2: not a 'key value' line"},
  };
  for (const Case& c : cases) {
    const std::string msg = refusal([&] { parse_config_text("config.txt", c.text); });
    EXPECT_NE(msg.find(c.want), std::string::npos) << "got: " << msg << "\nwant: " << c.want;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
}

TEST(RunText, ReadsAreBoundedAndRegularFilesOnly) {
  const std::string dir = ::testing::TempDir() + "loadkit_run_text/";
  std::filesystem::create_directories(dir);
  std::filesystem::remove(dir + "zero");
  std::filesystem::create_symlink("/dev/zero", dir + "zero");
  EXPECT_NE(refusal([&] { read_config_text(dir + "zero"); }).find("not a regular file"),
            std::string::npos);
  engine::write_file_atomic(dir + "config.txt", std::string(kMaxConfigTextBytes + 1, 'a'));
  EXPECT_NE(refusal([&] { read_config_text(dir + "config.txt"); }).find("cap"), std::string::npos);
  engine::write_file_atomic(dir + "config.txt", std::string(kConfig));
  EXPECT_EQ(read_config_text(dir + "config.txt").size(), 8u);
}

TEST(RunText, StrictNumbers) {
  std::uint64_t u = 0;
  EXPECT_TRUE(parse_u64("18446744073709551615", &u));
  EXPECT_EQ(u, ~0ull);
  EXPECT_FALSE(parse_u64("18446744073709551616", &u));
  EXPECT_FALSE(parse_u64("+1", &u));
  EXPECT_FALSE(parse_u64(" 1", &u));
  EXPECT_FALSE(parse_u64("", &u));
  double d = 0;
  EXPECT_TRUE(parse_finite("-1.5e-3", &d));
  EXPECT_FALSE(parse_finite("nan", &d));
  EXPECT_FALSE(parse_finite("1e999", &d));
  EXPECT_FALSE(parse_finite("0x10", &d));
  EXPECT_FALSE(parse_finite("1.0 ", &d));
}

}  // namespace
}  // namespace agent
