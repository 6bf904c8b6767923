#include "arena/fixed_vector.h"

#include <gtest/gtest.h>

#include <type_traits>

namespace {

TEST(FixedVector, PushPastCapacityThrowsCapacityError) {
  arena::FixedVector<int, 3> v;
  v.push_back(1);
  v.push_back(2);
  v.push_back(3);
  EXPECT_TRUE(v.full());
  EXPECT_THROW(v.push_back(4), arena::CapacityError);
  EXPECT_FALSE(v.try_push_back(4));
  EXPECT_EQ(v.size(), 3u);
}

TEST(FixedVector, EraseKeepsOrderAndClearsTail) {
  arena::FixedVector<int, 4> v;
  for (int i = 1; i <= 4; ++i) v.push_back(i);
  v.erase_at(1);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0], 1);
  EXPECT_EQ(v[1], 3);
  EXPECT_EQ(v[2], 4);
  EXPECT_EQ(v.data()[3], 0);  // raw bytes stay canonical for hashing
}

TEST(FixedVector, IsPlainData) {
  EXPECT_TRUE((std::is_trivially_copyable_v<arena::FixedVector<float, 8>>));
}

}  // namespace
