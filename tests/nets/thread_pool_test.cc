#include "nets/thread_pool.h"

#include <gtest/gtest.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "arena/alloc_counter.h"

namespace {

TEST(ThreadPool, RunsEveryTaskExactlyOnceForAnyThreadCount) {
  for (int threads : {1, 2, 3, 5}) {
    nets::ThreadPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (int tasks : {0, 1, 2, 7, 100}) {
      std::vector<int> hits(tasks, 0);
      std::vector<int> who(tasks, -1);
      // many regions in a row: a worker that missed or repeated a region would show here
      for (int rep = 0; rep < 50; ++rep)
        nets::parallel_for(&pool, tasks, [&](int t, int thread) {
          ++hits[t];
          who[t] = thread;
        });
      for (int t = 0; t < tasks; ++t) {
        EXPECT_EQ(hits[t], 50) << "threads " << threads << " task " << t;
        EXPECT_GE(who[t], 0);
        EXPECT_LT(who[t], threads);
      }
    }
    // regions of 2, 7 and 100 tasks, 50 each, went to the workers (none with one thread)
    EXPECT_EQ(pool.parallel_regions(), threads > 1 ? 150u : 0u);
  }
}

TEST(ThreadPool, ThreadIndexSelectsPrivateScratch) {
  nets::ThreadPool pool(3);
  // each thread writes its own slot only: a shared slot would race (and fail under TSan)
  std::int64_t slots[3] = {0, 0, 0};
  std::int64_t total = 0;
  for (int rep = 0; rep < 20; ++rep) {
    nets::parallel_for(&pool, 64, [&](int t, int thread) { slots[thread] += t; });
  }
  for (std::int64_t s : slots) total += s;
  EXPECT_EQ(total, 20 * (63 * 64 / 2));
}

TEST(ThreadPool, NestedCallsRunInlineOnTheCallingThread) {
  nets::ThreadPool pool(2);
  std::atomic<int> inner{0};
  std::atomic<bool> same_thread{true};
  nets::parallel_for(&pool, 4, [&](int, int outer_thread) {
    nets::parallel_for(&pool, 3, [&](int, int thread) {
      if (thread != outer_thread) same_thread = false;
      ++inner;
    });
  });
  EXPECT_EQ(inner.load(), 12);
  EXPECT_TRUE(same_thread.load());
}

TEST(ThreadPool, NullPoolRunsInOrderOnThisThread) {
  std::vector<int> order;
  nets::parallel_for(nullptr, 5, [&](int t, int thread) {
    EXPECT_EQ(thread, 0);
    order.push_back(t);
  });
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(ThreadPool, RefusesAThreadCountOutsideItsCapacity) {
  EXPECT_THROW(nets::ThreadPool(0), std::invalid_argument);
  EXPECT_THROW(nets::ThreadPool(nets::kMaxThreads + 1), std::invalid_argument);
  EXPECT_GE(nets::default_threads(), 1);
}

// The default follows the affinity mask (taskset, a Slurm allocation), not the machine's
// core count: a process bound to one CPU gets one learner thread.
TEST(ThreadPool, DefaultThreadsAreTheCpusThisProcessMayUse) {
  cpu_set_t all;
  CPU_ZERO(&all);
  ASSERT_EQ(sched_getaffinity(0, sizeof all, &all), 0);
  EXPECT_EQ(nets::usable_cpus(), CPU_COUNT(&all));
  EXPECT_EQ(nets::default_threads(), std::min(CPU_COUNT(&all), nets::kMaxThreads));
  int first = 0;
  while (!CPU_ISSET(first, &all)) ++first;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  ASSERT_EQ(sched_setaffinity(0, sizeof one, &one), 0);
  const int bound = nets::default_threads();
  ASSERT_EQ(sched_setaffinity(0, sizeof all, &all), 0);
  EXPECT_EQ(bound, 1);
}

TEST(ThreadPool, RegionsDoNotAllocateAndWorkersAllocationsAreCounted) {
  nets::ThreadPool pool(2);
  std::atomic<int> sink{0};
  auto work = [&](int t, int) { sink += t; };
  nets::parallel_for(&pool, 8, work);  // warm-up
  {
    arena::AllocGuard guard;
    for (int rep = 0; rep < 10; ++rep) nets::parallel_for(&pool, 8, work);
    EXPECT_EQ(guard.allocations(), 0u);
  }
  // an allocation inside a task on any thread reaches the caller's guard
  arena::AllocGuard guard;
  void* (*volatile alloc_fn)(std::size_t) = std::malloc;  // not optimized away
  nets::parallel_for(&pool, 16, [&](int, int) { std::free(alloc_fn(64)); });
  EXPECT_EQ(guard.allocations(), 16u);
}

}  // namespace
