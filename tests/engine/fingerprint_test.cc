#include "engine/fingerprint.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstring>
#include <string>

#include "engine/hash.h"
#include "engine/rng.h"

namespace {

TEST(Fingerprint, NamesCompilerFlagsSimdAndEigen) {
  const auto& fp = engine::build_fingerprint();
  const std::string flags = fp.flags;
  EXPECT_NE(flags.find("-ffp-contract=off"), std::string::npos) << flags;
  EXPECT_NE(flags.find("-march=x86-64-v3"), std::string::npos) << flags;
  EXPECT_EQ(flags.find("-march=native"), std::string::npos) << flags;
  EXPECT_EQ(flags.find("-ffast-math"), std::string::npos) << flags;
  EXPECT_EQ(fp.eigen.rfind("3.4", 0), 0u) << fp.eigen;
  EXPECT_NE(std::string(fp.simd).find("avx2"), std::string::npos);
  EXPECT_NE(fp.hash, 0u);
  EXPECT_NE(engine::describe(fp).find(engine::hex64(fp.hash)), std::string::npos);
}

TEST(Fingerprint, LayoutHashSeesSizeChanges) {
  const engine::LayoutItem a[] = {{"S", 16, 8}}, b[] = {{"S", 24, 8}};
  EXPECT_NE(engine::layout_hash(a, 1), engine::layout_hash(b, 1));
}

// Eigen's GEMM blocking follows the cache sizes it believes in. Pinning them makes the
// product bits independent of what the CPU query would say.
std::uint64_t product_hash() {
  engine::Rng r = engine::Rng::from_seed(1);
  Eigen::MatrixXf a(64, 3000), b(3000, 48);
  for (int i = 0; i < a.size(); ++i) a.data()[i] = r.uniform01f() - 0.5f;
  for (int i = 0; i < b.size(); ++i) b.data()[i] = r.uniform01f() - 0.5f;
  Eigen::MatrixXf c = a * b;
  return engine::hash_bytes(c.data(), sizeof(float) * c.size());
}

TEST(EigenCacheSizes, PinningMakesProductBitsIndependentOfCacheQuery) {
  engine::pin_eigen_cache_sizes();
  const auto pinned = product_hash();
  // A machine whose query reports a tiny L1/L2 blocks k differently...
  Eigen::setCpuCacheSizes(4 * 1024, 16 * 1024, 64 * 1024);
  const auto small = product_hash();
  // ...and pinning again restores the exact bits.
  engine::pin_eigen_cache_sizes();
  const auto repinned = product_hash();
  EXPECT_EQ(pinned, repinned);
  EXPECT_NE(pinned, small) << "cache sizes did not change the blocking: the test lost its point";
}

}  // namespace
