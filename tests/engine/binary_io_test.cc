#include "engine/binary_io.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "loadkit_binary_io_" + name;
}

std::string read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

TEST(ByteReader, ReadsPastTheEndFailAndStayFailed) {
  const std::uint8_t b[6] = {1, 0, 0, 0, 7, 8};
  engine::ByteReader r{b, sizeof b};
  std::uint32_t v = 0;
  EXPECT_TRUE(r.pod(&v));
  EXPECT_EQ(v, 1u);
  std::uint32_t w = 99;
  EXPECT_FALSE(r.pod(&w));  // 2 bytes left
  EXPECT_EQ(w, 99u);        // nothing written
  std::uint8_t c = 0;
  EXPECT_FALSE(r.pod(&c));  // sticky
  EXPECT_FALSE(r.ok);
}

TEST(ByteReader, CountsAreCheckedAgainstTheirCapAndTheBytesLeft) {
  std::vector<std::uint8_t> b;
  engine::ByteWriter w{b};
  w.pod(std::uint32_t{3});
  w.bytes("abcdef", 6);  // room for 3 two-byte items
  engine::ByteReader ok{b.data(), b.size()};
  std::uint32_t n = 0;
  EXPECT_TRUE(ok.count(&n, 10, 2));
  EXPECT_EQ(n, 3u);
  engine::ByteReader over_cap{b.data(), b.size()};
  EXPECT_FALSE(over_cap.count(&n, 2, 2));
  engine::ByteReader over_file{b.data(), b.size()};
  EXPECT_FALSE(over_file.count(&n, 10, 3));  // 3 x 3 > 6 bytes left
  // a forged huge count never reaches an allocation
  std::vector<std::uint8_t> huge;
  engine::ByteWriter hw{huge};
  hw.pod(std::uint64_t{0xFFFFFFFFFFFFFFF0ull});
  engine::ByteReader hr{huge.data(), huge.size()};
  std::uint64_t big = 0;
  EXPECT_FALSE(hr.count(&big, ~0ull, 1));
}

TEST(AtomicFile, WritesWholeFilesOrLeavesTheOldOne) {
  const std::string path = temp_path("atomic.txt");
  engine::write_file_atomic(path, std::string("first"));
  EXPECT_EQ(read_all(path), "first");
  {
    engine::AtomicFile f(path);
    f.write("second", 6);
    EXPECT_EQ(read_all(path), "first");  // not visible before commit
  }  // destroyed uncommitted: the old file stays, the tmp is gone
  EXPECT_EQ(read_all(path), "first");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  engine::write_file_atomic(path, std::string("third"));
  EXPECT_EQ(read_all(path), "third");
  EXPECT_THROW(engine::write_file_atomic("", std::string("x")), engine::IoError);
  EXPECT_FALSE(std::filesystem::exists(".tmp"));
  EXPECT_THROW(engine::write_file_atomic(temp_path("no_such_dir/x"), std::string("x")),
               engine::IoError);
}

// A full disk (here a file-size limit, as `ulimit -f` sets it): one error, the previous
// file intact, no PATH.tmp left behind.
TEST(AtomicFile, AFullDiskRemovesTheTemporaryAndKeepsTheOldFile) {
  const std::string path = temp_path("full.bin");
  engine::write_file_atomic(path, std::string("good"));
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    signal(SIGXFSZ, SIG_IGN);  // writes past the limit fail with EFBIG instead
    rlimit lim{};
    lim.rlim_cur = lim.rlim_max = 64 * 1024;
    setrlimit(RLIMIT_FSIZE, &lim);
    const std::vector<std::uint8_t> big(1 << 20, 7);
    int status = 0;
    try {
      engine::write_file_atomic(path, big);
      status = 2;  // accepted
    } catch (const engine::IoError& e) {
      status = std::string(e.what()).find(path) != std::string::npos ? 0 : 3;
    }
    _exit(status);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(read_all(path), "good");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(ReadFileCapped, RefusesDevicesFifosAndFilesOverTheCap) {
  std::vector<std::uint8_t> out;
  std::string err;
  const std::string path = temp_path("capped.txt");
  engine::write_file_atomic(path, std::string("0123456789"));
  EXPECT_TRUE(engine::read_file_capped(path, 10, &out, &err)) << err;
  EXPECT_EQ(out.size(), 10u);
  EXPECT_FALSE(engine::read_file_capped(path, 9, &out, &err));
  EXPECT_NE(err.find("cap"), std::string::npos) << err;
  // a symlink to /dev/zero would be read until memory runs out
  const std::string link = temp_path("zero_link");
  std::filesystem::remove(link);
  std::filesystem::create_symlink("/dev/zero", link);
  EXPECT_FALSE(engine::read_file_capped(link, 1 << 20, &out, &err));
  EXPECT_NE(err.find("not a regular file"), std::string::npos) << err;
  // a FIFO would block forever
  const std::string fifo = temp_path("fifo");
  std::filesystem::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_FALSE(engine::read_file_capped(fifo, 1 << 20, &out, &err));
  EXPECT_FALSE(engine::read_file_capped(temp_path("missing"), 10, &out, &err));
  EXPECT_NE(err.find("missing"), std::string::npos) << err;
  std::string text;
  EXPECT_TRUE(engine::read_text_capped(path, 100, &text, &err));
  EXPECT_EQ(text, "0123456789");
}

}  // namespace
