// FixedVector<T, N>: a vector with inline storage for at most N elements.
//
//   arena::FixedVector<Contact, kMaxContacts> contacts;   // no heap, ever
//   contacts.push_back(c);                                 // past N: arena::CapacityError
//
// For trivially copyable T it is itself trivially copyable, so it can live inside a
// state struct that is hashed and memcpy'd. Unused slots stay value-initialized so that
// hashing raw bytes is stable.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "arena/arena.h"

namespace arena {

template <class T, std::size_t N>
class FixedVector {
  static_assert(std::is_trivially_copyable_v<T>, "FixedVector holds plain data");
  static_assert(N > 0 && N < (1u << 31), "capacity out of range");

 public:
  using value_type = T;
  static constexpr std::size_t kCapacity = N;

  std::size_t size() const { return size_; }
  static constexpr std::size_t capacity() { return N; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == N; }

  T& push_back(const T& v) {
    if (size_ == N) throw_capacity(__PRETTY_FUNCTION__, N);
    items_[size_] = v;
    return items_[size_++];
  }
  // Returns false instead of throwing when full (for callers with a documented policy).
  bool try_push_back(const T& v) {
    if (size_ == N) return false;
    items_[size_++] = v;
    return true;
  }
  void pop_back() {
    if (size_ > 0) items_[--size_] = T{};
  }
  // Removes index i by shifting the tail down: keeps order, so iteration stays fixed.
  void erase_at(std::size_t i) {
    if (i >= size_) return;
    for (std::size_t k = i + 1; k < size_; ++k) items_[k - 1] = items_[k];
    items_[--size_] = T{};
  }
  void clear() {
    for (std::size_t k = 0; k < size_; ++k) items_[k] = T{};
    size_ = 0;
  }

  T& operator[](std::size_t i) { return items_[i]; }
  const T& operator[](std::size_t i) const { return items_[i]; }
  T& back() { return items_[size_ - 1]; }
  const T& back() const { return items_[size_ - 1]; }
  T* begin() { return items_; }
  T* end() { return items_ + size_; }
  const T* begin() const { return items_; }
  const T* end() const { return items_ + size_; }
  T* data() { return items_; }
  const T* data() const { return items_; }

 private:
  T items_[N]{};
  std::uint32_t size_ = 0;
};

}  // namespace arena
