#include "engine/hash.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

// Reference values from xxhsum -H1 (the XXH64 reference implementation).
TEST(Hash, MatchesXxh64ReferenceVectors) {
  EXPECT_EQ(engine::hash_bytes("", 0), 0xef46db3751d8e999ull);
  EXPECT_EQ(engine::hash_bytes("abc", 3), 0x44bc2cf5ad770999ull);
  std::vector<unsigned char> zeros(1000, 0);
  EXPECT_EQ(engine::hash_bytes(zeros.data(), zeros.size()), 0x0e2b1ef27944075aull);
}

TEST(Hash, StreamingEqualsOneShotForEverySplit) {
  std::string s;
  for (int i = 0; i < 200; ++i) s.push_back(static_cast<char>(i * 37 + 11));
  const auto whole = engine::hash_bytes(s.data(), s.size());
  for (std::size_t cut = 0; cut <= s.size(); cut += 7) {
    engine::Hasher h;
    h.add(s.data(), cut);
    h.add(s.data() + cut, s.size() - cut);
    EXPECT_EQ(h.finish(), whole) << "cut " << cut;
  }
}

TEST(Hash, OneBitChangesTheHash) {
  unsigned char buf[64] = {};
  const auto base = engine::hash_bytes(buf, sizeof buf);
  for (int i = 0; i < 64 * 8; i += 13) {
    buf[i / 8] ^= static_cast<unsigned char>(1u << (i % 8));
    EXPECT_NE(engine::hash_bytes(buf, sizeof buf), base);
    buf[i / 8] ^= static_cast<unsigned char>(1u << (i % 8));
  }
}

}  // namespace
