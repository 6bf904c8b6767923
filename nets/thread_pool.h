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
  void run(int tasks, TaskFn fn, void* ctx);
  // Tasks the workers (not the caller) have run since construction: tests use it to check
  // that a comparison across thread counts did split work.
  std::uint64_t worker_tasks() const { return worker_tasks_.load(std::memory_order_relaxed); }

 private:
  void worker_main(int index);
  static void* worker_entry(void* arg);
  void run_tasks(int thread);
  void shutdown();  // stops and joins the workers; idempotent

  int threads_ = 1;
  pthread_t workers_[kMaxThreads] = {};
  std::mutex mu_;
  std::condition_variable wake_, done_cv_;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> next_{0}, finished_{0};
  std::atomic<bool> busy_{false}, stop_{false};
  std::atomic<std::uint64_t> worker_allocs_{0}, worker_bytes_{0}, worker_tasks_{0};
  struct WorkerArg {
    ThreadPool* pool = nullptr;
    int index = 0;
  };
  WorkerArg args_[kMaxThreads];
  bool counting_ = false;  // the caller had an AllocGuard alive when the region started
  int tasks_ = 0;
  TaskFn fn_ = nullptr;
  void* ctx_ = nullptr;
};

// Threads of the machine (std::thread::hardware_concurrency, at least 1, at most kMaxThreads).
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
