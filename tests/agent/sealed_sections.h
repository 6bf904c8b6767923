// Test and fuzz helper for damage behind checksums: the sections of an agent::Writer file (each
// followed by the XXH64 of its bytes) found from their checksums, and resealed after an
// edit, as someone who recomputes the checksums would leave the file.
#pragma once

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "engine/hash.h"

namespace agent_test {

inline std::string read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}
inline void write_bytes(const std::string& path, const std::string& b) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << b;
}

// Offsets where each section's checksum begins. Bytes: std::string or std::vector<uint8_t>.
template <class Bytes>
std::vector<std::size_t> section_ends(const Bytes& b) {
  std::vector<std::size_t> ends;
  engine::Hasher h;
  std::size_t start = 0;
  for (std::size_t p = 0; p + 8 <= b.size();) {
    std::uint64_t sum;
    std::memcpy(&sum, b.data() + p, 8);
    if (p > start && h.finish() == sum) {
      ends.push_back(p);
      h = engine::Hasher();
      p += 8;
      start = p;
      continue;
    }
    h.add(b.data() + p, 1);
    ++p;
  }
  return ends;
}
// First byte of section k.
inline std::size_t section_begin(const std::vector<std::size_t>& ends, std::size_t k) {
  return k == 0 ? 0 : ends[k - 1] + 8;
}
// Recomputes the checksum after each section that is still whole.
template <class Bytes>
void reseal(Bytes& b, const std::vector<std::size_t>& ends) {
  for (std::size_t k = 0; k < ends.size() && ends[k] + 8 <= b.size(); ++k) {
    const std::size_t s = section_begin(ends, k);
    const std::uint64_t sum = engine::hash_bytes(b.data() + s, ends[k] - s);
    std::memcpy(b.data() + ends[k], &sum, 8);
  }
}

}  // namespace agent_test
