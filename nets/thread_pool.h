// A fixed pool of worker threads for the learner's products, created once at start-up.
//
//   nets::ThreadPool pool(2);                    // starts 1 worker; the caller is thread 0
//   nets::parallel_for(&pool, tasks, [&](int task, int thread) { ... });   // blocks
//   model.pool = &pool;                          // nets layers split their work over it
//
// Results never depend on which thread runs a task: callers split work into tasks whose
// outputs are disjoint and whose every element is computed by the same operations for any
// thread count (docs/nets.md "Threads"). `thread` (0..threads()-1) only selects per-thread
// scratch. A null pool, a one-thread pool, or a call from inside a task runs the tasks in
// order on the calling thread.
//
// No allocation after construction; one caller at a time (a second concurrent caller is a
// std::logic_error). Heap allocations a worker makes during a region are added to the
// caller's arena::AllocGuard count, so allocation tests see every thread.
#pragma once

#include <pthread.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <type_traits>

namespace nets {

// More threads than this gain nothing on the product shapes of either preset (a batch of
// 50 gives ~20 row blocks per layer); past it the constructor throws std::invalid_argument.
inline constexpr int kMaxThreads = 64;

class ThreadPool {
 public:
  using TaskFn = void (*)(void* ctx, int task, int thread);

  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return threads_; }
  // Runs fn(ctx, t, thread) for every t in [0, tasks) and returns when all are done.
  // At most kMaxRegionTasks tasks (std::logic_error past it).
  void run(int tasks, TaskFn fn, void* ctx);
  static constexpr int kMaxRegionTasks = (1 << 20) - 1;
  // Regions handed to the workers (two or more tasks) since construction: tests use it to
  // check that a comparison across thread counts did split work. It does not depend on
  // timing (which thread took which task does).
  std::uint64_t parallel_regions() const { return parallel_regions_; }

 private:
  void worker_main(int index);
  static void* worker_entry(void* arg);
  // Claims and runs tasks of region `gen` until none is left (thread: 0 = the caller).
  void work(int thread, std::uint32_t gen);
  void shutdown();  // stops and joins the workers; idempotent

  // One word says which region is open and which task is next, so that a worker the OS
  // descheduled can never take a task of a region other than the one it read: gen (24
  // bits) | next task (20 bits) | task count (20 bits). A region finishes when its tasks
  // are done, not when every worker has looked at it, so a late worker never stalls it.
  static constexpr int kTaskBits = 20;
  std::atomic<std::uint64_t> state_{0};
  std::atomic<int> done_{0};  // tasks of the open region finished

  int threads_ = 1;
  pthread_t workers_[kMaxThreads] = {};
  std::mutex mu_;
  std::condition_variable wake_, done_cv_;
  std::atomic<bool> busy_{false}, stop_{false};
  std::atomic<std::uint64_t> worker_allocs_{0}, worker_bytes_{0};
  std::uint64_t parallel_regions_ = 0;  // written by the caller only
  struct WorkerArg {
    ThreadPool* pool = nullptr;
    int index = 0;
  };
  WorkerArg args_[kMaxThreads];
  // the open region (written by the caller before it publishes state_, read after a claim)
  bool counting_ = false;  // the caller had an AllocGuard alive when the region started
  TaskFn fn_ = nullptr;
  void* ctx_ = nullptr;
};

// CPUs this process may run on, at least 1: its affinity mask, which taskset, a Slurm
// allocation or a cgroup cpuset narrow (std::thread::hardware_concurrency counts the whole
// machine's, many times a Slurm cell's share on a large node).
int usable_cpus();
// The learner's default thread count: usable_cpus(), at most kMaxThreads.
int default_threads();

// f(task, thread) for task in [0, tasks); f is called by reference (no copy, no allocation).
template <class F>
void parallel_for(ThreadPool* pool, int tasks, F&& f) {
  if (pool == nullptr || pool->threads() == 1 || tasks <= 1) {
    for (int t = 0; t < tasks; ++t) f(t, 0);
    return;
  }
  using Fn = std::remove_reference_t<F>;
  pool->run(
      tasks, [](void* c, int t, int th) { (*static_cast<Fn*>(c))(t, th); },
      const_cast<void*>(static_cast<const void*>(&f)));
}

inline int pool_threads(const ThreadPool* pool) {
  return pool == nullptr ? 1 : pool->threads();
}

}  // namespace nets
