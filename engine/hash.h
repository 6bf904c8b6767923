// 64-bit hashing of raw bytes (the XXH64 algorithm), for state and observation hashes.
//
//   uint64_t h = engine::hash_bytes(data, size);            // one shot
//   engine::Hasher hs; hs.add(&x, sizeof x); hs.add_pod(y); uint64_t h = hs.finish();
//
// The streaming Hasher gives the same value as one hash_bytes over the concatenation, so
// a struct hashed field by field in its declared order equals the hash of those bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace engine {

std::uint64_t hash_bytes(const void* data, std::size_t size, std::uint64_t seed = 0);

class Hasher {
 public:
  explicit Hasher(std::uint64_t seed = 0);
  void add(const void* data, std::size_t size);
  template <class T>
  void add_pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>, "hash plain data only");
    add(&v, sizeof(T));
  }
  std::uint64_t finish() const;

 private:
  std::uint64_t v_[4];
  std::uint64_t seed_;
  std::uint64_t total_ = 0;
  unsigned char buf_[32];
  std::size_t buffered_ = 0;
};

// Combines two hashes (order matters).
inline std::uint64_t hash_combine(std::uint64_t a, std::uint64_t b) {
  return a ^ (b + 0x9E3779B97F4A7C15ull + (a << 6) + (a >> 2));
}

}  // namespace engine
