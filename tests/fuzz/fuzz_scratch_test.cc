#include "fuzz/fuzz_scratch.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace {

// The pid of a child that has exited and been reaped: a process that no longer exists.
long dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

void touch_dir(const fs::path& d) {
  fs::create_directories(d);
  std::ofstream(d / "checkpoint.bin") << "scratch";
}

}  // namespace

TEST(FuzzScratch, OwnerPidReadsOnlyPrefixDotDigits) {
  EXPECT_EQ(fuzz_scratch::owner_pid("pfx.123", "pfx"), 123);
  EXPECT_EQ(fuzz_scratch::owner_pid("pfx.", "pfx"), -1);
  EXPECT_EQ(fuzz_scratch::owner_pid("pfx.12a", "pfx"), -1);
  EXPECT_EQ(fuzz_scratch::owner_pid("pfx_123", "pfx"), -1);
  EXPECT_EQ(fuzz_scratch::owner_pid("other.123", "pfx"), -1);
  EXPECT_EQ(fuzz_scratch::owner_pid("pfx.1234567890", "pfx"), -1);  // no pid has 10 digits
}

TEST(FuzzScratch, RemovesTheScratchOfDeadProcessesOnly) {
  const fs::path base = fs::temp_directory_path() / "loadkit_fuzz_scratch_test";
  fs::remove_all(base);
  const long dead = dead_pid();
  const std::string d = std::to_string(dead);
  touch_dir(base / ("pfx." + d));  // a killed run's: removed
  std::ofstream(base / ("pfx." + std::to_string(dead_pid()))) << "file scratch";  // removed
  touch_dir(base / ("pfx." + std::to_string(::getpid())));   // this process's: kept
  touch_dir(base / ("pfx." + std::to_string(::getppid())));  // a live process's: kept
  touch_dir(base / "pfx.notapid");                           // not a scratch name: kept
  touch_dir(base / ("other." + d));                          // another prefix: kept
  fuzz_scratch::remove_stale(base.string(), "pfx");
  int left = 0;
  for (const auto& e : fs::directory_iterator(base)) {
    ++left;
    EXPECT_NE(fuzz_scratch::owner_pid(e.path().filename().string(), "pfx"), dead);
  }
  EXPECT_EQ(left, 4);
  EXPECT_TRUE(fs::exists(base / ("pfx." + std::to_string(::getpid())) / "checkpoint.bin"));
  EXPECT_TRUE(fs::exists(base / ("other." + d) / "checkpoint.bin"));

  // path() cleans the same way and names this process's entry under $TMPDIR
  touch_dir(base / ("pfx." + std::to_string(dead_pid())));
  const char* old = std::getenv("TMPDIR");
  const std::string saved = old != nullptr ? old : "";
  ::setenv("TMPDIR", base.c_str(), 1);
  const std::string p = fuzz_scratch::path("pfx");
  if (old != nullptr)
    ::setenv("TMPDIR", saved.c_str(), 1);
  else
    ::unsetenv("TMPDIR");
  EXPECT_EQ(p, (base / ("pfx." + std::to_string(::getpid()))).string());
  left = 0;
  for (const auto& e : fs::directory_iterator(base)) left += e.is_directory() ? 1 : 0;
  EXPECT_EQ(left, 4);
  fs::remove_all(base);
}
