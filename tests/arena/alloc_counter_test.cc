#include "arena/alloc_counter.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <vector>

#include "arena/heap_redirect.h"

namespace {

// Keeps the compiler from eliding an allocation whose result is never read.
void* volatile g_sink;

TEST(AllocGuard, CatchesDeliberateAllocations) {
  arena::AllocGuard guard;
  {
    auto p = std::make_unique<int>(3);
    g_sink = p.get();
    std::vector<double> v(100);
    g_sink = v.data();
    void* raw = std::malloc(17);
    g_sink = raw;
    std::free(raw);
  }
  EXPECT_EQ(guard.allocations(), 3u);
  EXPECT_GE(guard.bytes(), sizeof(int) + 800 + 17);
}

TEST(AllocGuard, SeesNothingWhenNothingAllocates) {
  int x[16] = {};
  arena::AllocGuard guard;
  for (int i = 0; i < 16; ++i) x[i] += i;
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(x[15], 15);
}

TEST(AllocGuard, Nests) {
  arena::AllocGuard outer;
  std::unique_ptr<int> a(new int(1));
  g_sink = a.get();
  {
    arena::AllocGuard inner;
    std::unique_ptr<int> b(new int(2));
    g_sink = b.get();
    EXPECT_EQ(inner.allocations(), 1u);
  }
  EXPECT_EQ(outer.allocations(), 2u);
}

TEST(HeapRedirect, ServesOperatorNewFromArena) {
  arena::Arena scratch(64 * 1024, "redirect");
  arena::AllocGuard guard;
  {
    arena::HeapRedirect redirect(scratch, "test");
    std::vector<int> v;
    for (int i = 0; i < 1000; ++i) v.push_back(i);  // several regrowths
    EXPECT_TRUE(scratch.contains(v.data()));
    EXPECT_GT(scratch.used(), 4000u);
  }
  EXPECT_EQ(scratch.used(), 0u);       // released with the scope
  EXPECT_EQ(guard.allocations(), 0u);  // and the real heap never saw it
  EXPECT_GT(arena::redirected_allocations(), 0u);
}

TEST(HeapRedirect, OverflowIsLoud) {
  arena::Arena scratch(1024, "tiny");
  arena::HeapRedirect redirect(scratch, "overflow test");
  EXPECT_THROW({ std::vector<char> v(4096); }, arena::ArenaOverflow);
}

}  // namespace
