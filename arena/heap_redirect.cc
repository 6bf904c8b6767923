// Global operator new/delete replacements. Outside a HeapRedirect scope they forward to
// malloc/free (so malloc-level counters in tests still see them); inside one they bump-
// allocate from the scope's arena.
#include "arena/heap_redirect.h"

#include <cstdlib>
#include <new>

namespace arena {

namespace {
thread_local HeapRedirect* t_active = nullptr;
thread_local std::size_t t_redirected = 0;
// Arenas that have ever served redirected memory on this thread, so a delete that comes
// after its scope closed is still recognized as arena memory. Bounded: see kMaxRedirectArenas.
constexpr int kMaxRedirectArenas = 16;  // distinct redirect arenas per thread; past it: abort
thread_local const Arena* t_known[kMaxRedirectArenas] = {};
thread_local int t_known_count = 0;

bool is_arena_memory(const void* p) {
  for (int i = 0; i < t_known_count; ++i)
    if (t_known[i]->contains(p)) return true;
  return false;
}
}  // namespace

HeapRedirect::HeapRedirect(Arena& a, const char* site)
    : arena_(a), mark_(a.mark()), site_(site), outer_(t_active) {
  bool known = false;
  for (int i = 0; i < t_known_count; ++i) known |= (t_known[i] == &a);
  if (!known) {
    if (t_known_count == kMaxRedirectArenas) std::abort();
    t_known[t_known_count++] = &a;
  }
  t_active = this;
}

HeapRedirect::~HeapRedirect() {
  arena_.release(mark_);
  t_active = outer_;
}

std::size_t redirected_allocations() {
  return t_redirected;
}

void forget_redirect_arena(const Arena* a) {
  int k = 0;
  for (int i = 0; i < t_known_count; ++i)
    if (t_known[i] != a) t_known[k++] = t_known[i];
  for (int i = k; i < t_known_count; ++i) t_known[i] = nullptr;
  t_known_count = k;
}

void* redirected_new(std::size_t n, std::size_t align) {
  HeapRedirect* r = t_active;
  ++t_redirected;
  return r->arena_.alloc(n, align, AllocSite{"heap_redirect", 0, r->site_});
}

}  // namespace arena

namespace {
void* heap_new(std::size_t n, std::size_t align) {
  if (arena::t_active != nullptr) return arena::redirected_new(n, align);
  if (n == 0) n = 1;
  void* p = align <= alignof(std::max_align_t)
                ? std::malloc(n)
                : std::aligned_alloc(align, (n + align - 1) / align * align);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void heap_delete(void* p) {
  if (p == nullptr || arena::is_arena_memory(p)) return;
  std::free(p);
}
}  // namespace

void* operator new(std::size_t n) {
  return heap_new(n, alignof(std::max_align_t));
}
void* operator new[](std::size_t n) {
  return heap_new(n, alignof(std::max_align_t));
}
void* operator new(std::size_t n, std::align_val_t a) {
  return heap_new(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return heap_new(n, static_cast<std::size_t>(a));
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return heap_new(n, alignof(std::max_align_t));
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return heap_new(n, alignof(std::max_align_t));
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept {
  heap_delete(p);
}
void operator delete[](void* p) noexcept {
  heap_delete(p);
}
void operator delete(void* p, std::size_t) noexcept {
  heap_delete(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  heap_delete(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  heap_delete(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  heap_delete(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  heap_delete(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  heap_delete(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  heap_delete(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  heap_delete(p);
}
