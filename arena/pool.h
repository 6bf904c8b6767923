// Pool<T, N>: N fixed slots with generation-checked handles.
//
//   arena::Pool<Body, kMaxBodies> bodies;
//   arena::Handle h = bodies.acquire();     // invalid handle when full
//   if (Body* b = bodies.get(h)) ...        // nullptr once h was released (stale)
//   bodies.release(h);
//
// Free slots are reused lowest index first, so the slot a handle lands in depends only
// on the sequence of acquire/release calls, never on addresses.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace arena {

struct Handle {
  std::uint32_t index = 0;
  std::uint32_t generation = 0;  // 0 is never a live generation
  bool valid() const { return generation != 0; }
  bool operator==(const Handle& o) const { return index == o.index && generation == o.generation; }
};

template <class T, std::size_t N>
class Pool {
  static_assert(std::is_trivially_copyable_v<T>, "Pool holds plain data");

 public:
  static constexpr std::size_t kCapacity = N;

  Handle acquire() {
    for (std::uint32_t i = 0; i < N; ++i) {
      if (!live_[i]) {
        live_[i] = 1;
        if (++generation_[i] == 0) generation_[i] = 1;  // skip 0 on wrap
        items_[i] = T{};
        ++count_;
        return Handle{i, generation_[i]};
      }
    }
    return Handle{};
  }
  void release(Handle h) {
    if (get(h) == nullptr) return;
    live_[h.index] = 0;
    items_[h.index] = T{};
    --count_;
  }
  T* get(Handle h) {
    if (h.index >= N || !live_[h.index] || generation_[h.index] != h.generation) return nullptr;
    return &items_[h.index];
  }
  const T* get(Handle h) const { return const_cast<Pool*>(this)->get(h); }
  std::size_t size() const { return count_; }
  static constexpr std::size_t capacity() { return N; }

 private:
  T items_[N]{};
  std::uint32_t generation_[N]{};
  unsigned char live_[N]{};
  std::uint32_t count_ = 0;
};

}  // namespace arena
