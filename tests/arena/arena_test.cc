#include "arena/arena.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

namespace {

TEST(Arena, BlocksAre64ByteAligned) {
  arena::Arena a(4096, "test");
  for (int i = 0; i < 10; ++i) {
    char* p = LK_ALLOC(a, char, 3);  // odd sizes must not break alignment of the next
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % arena::kAlign, 0u);
  }
  EXPECT_EQ(a.used(), 9 * 64 + 3u);
}

TEST(Arena, MarkReleasesAndHighWaterStays) {
  arena::Arena a(1024, "test");
  float* first = LK_ALLOC(a, float, 4);
  {
    arena::Mark m(a);
    LK_ALLOC(a, float, 100);
    EXPECT_GT(a.used(), 400u);
  }
  EXPECT_EQ(a.used(), 16u);
  EXPECT_GE(a.high_water(), 416u);
  float* again = LK_ALLOC(a, float, 1);
  EXPECT_EQ(reinterpret_cast<char*>(again) - reinterpret_cast<char*>(first), 64);
}

TEST(Arena, OverflowNamesSiteRequestAndCapacity) {
  arena::Arena a(256, "scratch");
  try {
    LK_ALLOC(a, double, 1000);
    FAIL() << "expected overflow";
  } catch (const arena::ArenaOverflow& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("scratch"), std::string::npos) << msg;
    EXPECT_NE(msg.find("arena_test.cc"), std::string::npos) << msg;
    EXPECT_NE(msg.find("double[1000]"), std::string::npos) << msg;
    EXPECT_NE(msg.find("8000"), std::string::npos) << msg;
    EXPECT_NE(msg.find("256"), std::string::npos) << msg;
  }
  EXPECT_EQ(a.used(), 0u);  // a failed request changes nothing
}

TEST(Arena, ExactFitSucceedsOneMoreByteFails) {
  arena::Arena a(128, "fit");
  LK_ALLOC(a, char, 128);
  EXPECT_THROW(LK_ALLOC(a, char, 1), arena::ArenaOverflow);
}

TEST(Arena, ReleaseAboveUseIsRefused) {
  arena::Arena a(128, "order");
  EXPECT_THROW(a.release(64), arena::ArenaOverflow);
}

TEST(Arena, ZeroedAllocationIsZero) {
  arena::Arena a(1024, "z");
  int* p = LK_ALLOC(a, int, 64);
  for (int i = 0; i < 64; ++i) p[i] = 7;
  a.reset();
  int* q = LK_ALLOC_ZEROED(a, int, 64);
  ASSERT_EQ(p, q);
  for (int i = 0; i < 64; ++i) EXPECT_EQ(q[i], 0);
}

}  // namespace
