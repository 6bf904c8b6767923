#include "nets/thread_pool.h"

#include <sched.h>
#include <unistd.h>

#include <stdexcept>
#include <string>

#include "arena/alloc_counter.h"

namespace nets {

namespace {

// Index of this thread inside the region it is running (-1 outside any region): a nested
// parallel_for runs inline and keeps the thread's own scratch slot.
thread_local int t_region_thread = -1;

// Spins before a thread sleeps on a condition variable: a region of the learner lasts tens
// to hundreds of microseconds and follows the previous one within microseconds, so a short
// spin saves a futex wake-up per region; a longer one would burn a shared core.
constexpr int kSpinIterations = 2000;

// 8 MiB: Linux's default main-thread stack, on which the single-threaded learner runs.
constexpr std::size_t kWorkerStackBytes = 8u << 20;

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

}  // namespace

int usable_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

int default_threads() {
  const int n = usable_cpus();
  return n > kMaxThreads ? kMaxThreads : n;
}

ThreadPool::ThreadPool(int threads) : threads_(threads) {
  if (threads < 1 || threads > kMaxThreads)
    throw std::invalid_argument("threads " + std::to_string(threads) + " outside 1.." +
                                std::to_string(kMaxThreads));
  // Eigen packs GEMM panels on the stack (up to EIGEN_STACK_ALLOCATION_LIMIT, 2 MB, per
  // product), so workers get a stack the size of the main thread's default.
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, kWorkerStackBytes);
  for (int i = 1; i < threads_; ++i) {
    WorkerArg* a = &args_[i];
    a->pool = this;
    a->index = i;
    if (pthread_create(&workers_[i], &attr, &ThreadPool::worker_entry, a) != 0) {
      pthread_attr_destroy(&attr);
      threads_ = i;  // join the ones that started
      shutdown();
      throw std::runtime_error("nets::ThreadPool: cannot start thread " + std::to_string(i));
    }
  }
  pthread_attr_destroy(&attr);
}

void* ThreadPool::worker_entry(void* arg) {
  WorkerArg* a = static_cast<WorkerArg*>(arg);
  a->pool->worker_main(a->index);
  return nullptr;
}

ThreadPool::~ThreadPool() {
  shutdown();
}

void ThreadPool::shutdown() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_.store(true, std::memory_order_release);
  }
  wake_.notify_all();
  for (int i = 1; i < threads_; ++i) pthread_join(workers_[i], nullptr);
  threads_ = 1;
}

namespace {

constexpr std::uint64_t kTaskMask = (1u << 20) - 1;
inline std::uint32_t gen_of(std::uint64_t s) {
  return static_cast<std::uint32_t>(s >> 40);
}
inline int next_of(std::uint64_t s) {
  return static_cast<int>((s >> 20) & kTaskMask);
}
inline int count_of(std::uint64_t s) {
  return static_cast<int>(s & kTaskMask);
}

}  // namespace

void ThreadPool::work(int thread, std::uint32_t gen) {
  const int saved = t_region_thread;
  t_region_thread = thread;
  for (;;) {
    std::uint64_t s = state_.load(std::memory_order_acquire);
    if (gen_of(s) != gen || next_of(s) >= count_of(s)) break;
    if (!state_.compare_exchange_weak(s, s + (std::uint64_t{1} << kTaskBits),
                                      std::memory_order_acq_rel, std::memory_order_relaxed))
      continue;
    const int task = next_of(s), count = count_of(s);
    // the claim happens-after the caller's writes of the region; the region cannot end
    // (and those fields change) before this task's done_ increment below
    if (thread != 0 && counting_) {
      arena::CountScope scope;
      const std::uint64_t n0 = arena::counted_allocations(), b0 = arena::counted_bytes();
      fn_(ctx_, task, thread);
      worker_allocs_.fetch_add(arena::counted_allocations() - n0, std::memory_order_relaxed);
      worker_bytes_.fetch_add(arena::counted_bytes() - b0, std::memory_order_relaxed);
    } else {
      fn_(ctx_, task, thread);
    }
    if (done_.fetch_add(1, std::memory_order_acq_rel) + 1 == count) {
      std::lock_guard<std::mutex> lock(mu_);
      done_cv_.notify_one();
    }
  }
  t_region_thread = saved;
}

void ThreadPool::worker_main(int index) {
  std::uint32_t seen = 0;
  for (;;) {
    // wait for a new region (or stop): spin a little, then sleep
    std::uint32_t g = gen_of(state_.load(std::memory_order_acquire));
    for (int i = 0; g == seen && i < kSpinIterations && !stop_.load(std::memory_order_relaxed);
         ++i) {
      cpu_relax();
      g = gen_of(state_.load(std::memory_order_acquire));
    }
    if (g == seen) {
      std::unique_lock<std::mutex> lock(mu_);
      wake_.wait(lock, [&] {
        return stop_.load(std::memory_order_acquire) ||
               gen_of(state_.load(std::memory_order_acquire)) != seen;
      });
      g = gen_of(state_.load(std::memory_order_acquire));
    }
    if (stop_.load(std::memory_order_acquire)) return;
    seen = g;
    work(index, g);
  }
}

void ThreadPool::run(int tasks, TaskFn fn, void* ctx) {
  if (tasks <= 0) return;
  if (threads_ == 1 || tasks == 1 || t_region_thread >= 0) {
    const int thread = t_region_thread >= 0 ? t_region_thread : 0;
    for (int t = 0; t < tasks; ++t) fn(ctx, t, thread);
    return;
  }
  if (tasks > kMaxRegionTasks)
    throw std::logic_error("nets::ThreadPool::run: " + std::to_string(tasks) + " tasks (at most " +
                           std::to_string(kMaxRegionTasks) + ")");
  if (busy_.exchange(true, std::memory_order_acq_rel))
    throw std::logic_error("nets::ThreadPool::run called by two threads at once");
  ++parallel_regions_;
  fn_ = fn;
  ctx_ = ctx;
  counting_ = arena::counting();
  worker_allocs_.store(0, std::memory_order_relaxed);
  worker_bytes_.store(0, std::memory_order_relaxed);
  done_.store(0, std::memory_order_relaxed);
  std::uint32_t gen;
  {
    std::lock_guard<std::mutex> lock(mu_);
    gen = (gen_of(state_.load(std::memory_order_relaxed)) + 1) & 0xffffffu;
    state_.store((static_cast<std::uint64_t>(gen) << 40) | static_cast<std::uint64_t>(tasks),
                 std::memory_order_release);
  }
  wake_.notify_all();
  work(0, gen);
  // wait until every task is done (a worker may still be finishing one)
  for (int i = 0; done_.load(std::memory_order_acquire) != tasks && i < kSpinIterations; ++i)
    cpu_relax();
  if (done_.load(std::memory_order_acquire) != tasks) {
    std::unique_lock<std::mutex> lock(mu_);
    done_cv_.wait(lock, [&] { return done_.load(std::memory_order_acquire) == tasks; });
  }
  arena::add_counted(worker_allocs_.load(std::memory_order_relaxed),
                     worker_bytes_.load(std::memory_order_relaxed));
  busy_.store(false, std::memory_order_release);
}

}  // namespace nets
