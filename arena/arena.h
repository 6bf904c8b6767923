// Arena: one 64-byte-aligned block, bump allocation, scoped release.
//
//   arena::Arena scratch(1 << 20, "scratch");          // the only heap allocation
//   {
//     arena::Mark mark(scratch);                        // released at scope end
//     float* x = LK_ALLOC(scratch, float, n);           // records file:line and "float[n]"
//   }
//   scratch.high_water();                               // for sizing tests
//
// Overflow throws arena::ArenaOverflow naming the arena, the call site, the request and
// the capacity. There is no heap fallback: a too-small arena is a sizing bug to fix.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace arena {

// Every block handed out starts on a 64-byte boundary: a cache line and an AVX-512 lane,
// so vectorized reductions over arena memory group their sums the same way on every run.
inline constexpr std::size_t kAlign = 64;

// Where an allocation was asked for; kept in overflow messages.
struct AllocSite {
  const char* file;
  int line;
  const char* what;
};

class ArenaOverflow : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Arena {
 public:
  Arena() = default;
  Arena(std::size_t capacity, const char* name) { init(capacity, name); }
  ~Arena();
  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;
  Arena(Arena&& other) noexcept;
  Arena& operator=(Arena&& other) noexcept;

  // Allocates the block (capacity rounded up to kAlign). Call once, at start-up.
  void init(std::size_t capacity, const char* name);

  // Bump-allocates `bytes` aligned to `align` (a power of two, at most kAlign).
  void* alloc(std::size_t bytes, std::size_t align, AllocSite site);

  template <class T>
  T* alloc_array(std::size_t n, AllocSite site) {
    static_assert(alignof(T) <= kAlign, "over-aligned type");
    return static_cast<T*>(alloc(n * sizeof(T), kAlign, site));
  }

  // Zero-filled variant, for buffers whose initial value matters (hashing, accumulators).
  template <class T>
  T* alloc_zeroed(std::size_t n, AllocSite site) {
    T* p = alloc_array<T>(n, site);
    zero(p, n * sizeof(T));
    return p;
  }

  std::size_t mark() const { return used_; }
  void release(std::size_t mark);  // back to an earlier mark(); later marks are invalid
  void reset() { release(0); }

  std::size_t used() const { return used_; }
  std::size_t capacity() const { return capacity_; }
  std::size_t high_water() const { return high_water_; }
  const char* name() const { return name_; }
  bool contains(const void* p) const {
    auto a = reinterpret_cast<std::uintptr_t>(p), b = reinterpret_cast<std::uintptr_t>(base_);
    return base_ != nullptr && a >= b && a < b + capacity_;
  }
  const unsigned char* base() const { return base_; }

 private:
  static void zero(void* p, std::size_t bytes);
  unsigned char* base_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t used_ = 0;
  std::size_t high_water_ = 0;
  const char* name_ = "unnamed";
};

// RAII mark/release: everything allocated inside the scope is released when it ends.
class Mark {
 public:
  explicit Mark(Arena& a) : arena_(a), mark_(a.mark()) {}
  ~Mark() { arena_.release(mark_); }
  Mark(const Mark&) = delete;
  Mark& operator=(const Mark&) = delete;

 private:
  Arena& arena_;
  std::size_t mark_;
};

// Thrown by fixed-capacity containers when a named capacity is exceeded.
class CapacityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] void throw_capacity(const char* what, std::size_t capacity);

}  // namespace arena

// Allocation with the call site recorded: LK_ALLOC(arena, float, n).
#define LK_ALLOC(arena_ref, T, n) \
  (arena_ref).alloc_array<T>((n), ::arena::AllocSite{__FILE__, __LINE__, #T "[" #n "]"})
#define LK_ALLOC_ZEROED(arena_ref, T, n) \
  (arena_ref).alloc_zeroed<T>((n), ::arena::AllocSite{__FILE__, __LINE__, #T "[" #n "]"})
