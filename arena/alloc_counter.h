// AllocGuard: counts real heap allocations made on this thread while it is alive.
//
//   arena::AllocGuard guard;            // start counting (nests)
//   kitchen::step(m, d, action);
//   EXPECT_EQ(guard.allocations(), 0u);
//
// Counting happens at the malloc level (malloc/calloc/realloc/aligned_alloc/posix_memalign
// are interposed in every loadkit binary; under ASan the sanitizer's malloc hooks are
// used instead), so it sees operator new, std::vector, Eigen and third-party C code alike.
// The guard also turns off Eigen's malloc permission (EIGEN_RUNTIME_NO_MALLOC), which
// asserts in builds with assertions on.
#pragma once

#include <cstdint>

namespace arena {

class AllocGuard {
 public:
  AllocGuard();
  ~AllocGuard();
  AllocGuard(const AllocGuard&) = delete;
  AllocGuard& operator=(const AllocGuard&) = delete;

  std::uint64_t allocations() const;  // malloc-family calls since construction
  std::uint64_t bytes() const;        // bytes requested by them

 private:
  std::uint64_t start_count_;
  std::uint64_t start_bytes_;
  bool eigen_was_allowed_;
};

// Totals on this thread since start (counted only while some guard is alive).
std::uint64_t counted_allocations();
std::uint64_t counted_bytes();

// For thread pools, so that a guard on the calling thread sees its workers' allocations:
// the caller asks counting() when it hands out work, each worker counts inside a
// CountScope (no change to Eigen's malloc permission, which is process-wide), and the
// caller adds the workers' totals to its own with add_counted() when the work is done.
bool counting();
class CountScope {
 public:
  CountScope();
  ~CountScope();
  CountScope(const CountScope&) = delete;
  CountScope& operator=(const CountScope&) = delete;
};
void add_counted(std::uint64_t allocations, std::uint64_t bytes);

}  // namespace arena
