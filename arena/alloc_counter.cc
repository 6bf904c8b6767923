#include "arena/alloc_counter.h"

#include <Eigen/Core>
#include <cstddef>
#include <cstdlib>
#include <cstring>

namespace {
thread_local int t_depth = 0;
thread_local std::uint64_t t_count = 0;
thread_local std::uint64_t t_bytes = 0;

inline void note(std::size_t n) {
  if (t_depth > 0) {
    ++t_count;
    t_bytes += n;
  }
}
}  // namespace

#if defined(LOADKIT_SANITIZE)
// Declared here because GCC ships the sanitizer runtime but not this header.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void on_malloc(const volatile void*, std::size_t n) {
  note(n);
}
void on_free(const volatile void*) {}
bool install_hooks() {
  __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
  return true;
}
}  // namespace
#else
// glibc's real allocator entry points.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  note(n);
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note(a * b);
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note(n);
  return __libc_realloc(p, n);
}
void free(void* p) {
  __libc_free(p);
}
void* memalign(std::size_t align, std::size_t n) {
  note(n);
  return __libc_memalign(align, n);
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  note(n);
  return __libc_memalign(align, n);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  note(n);
  void* p = __libc_memalign(align, n);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}
namespace {
bool install_hooks() {
  return true;
}
}  // namespace
#endif

namespace arena {

AllocGuard::AllocGuard() {
  static const bool installed = install_hooks();
  (void)installed;
  ++t_depth;
  start_count_ = t_count;
  start_bytes_ = t_bytes;
  eigen_was_allowed_ = Eigen::internal::is_malloc_allowed();
  Eigen::internal::set_is_malloc_allowed(false);
}

AllocGuard::~AllocGuard() {
  --t_depth;
  Eigen::internal::set_is_malloc_allowed(eigen_was_allowed_);
}

std::uint64_t AllocGuard::allocations() const {
  return t_count - start_count_;
}
std::uint64_t AllocGuard::bytes() const {
  return t_bytes - start_bytes_;
}
std::uint64_t counted_allocations() {
  return t_count;
}
std::uint64_t counted_bytes() {
  return t_bytes;
}

bool counting() {
  return t_depth > 0;
}
CountScope::CountScope() {
  static const bool installed = install_hooks();
  (void)installed;
  ++t_depth;
}
CountScope::~CountScope() {
  --t_depth;
}
void add_counted(std::uint64_t allocations, std::uint64_t bytes) {
  if (t_depth > 0) {
    t_count += allocations;
    t_bytes += bytes;
  }
}

}  // namespace arena
