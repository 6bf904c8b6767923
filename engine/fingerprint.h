// Build fingerprint: which compiler, flags, SIMD level, Eigen version and struct layouts
// produced this binary. Stored in every trace and checkpoint; a mismatch is refused.
//
//   const engine::BuildFingerprint& fp = engine::build_fingerprint();
//   fp.hash;                                    // one 64-bit value to store and compare
//   std::string text = engine::describe(fp);    // what `loadkit version` prints
//
// Modules that persist structs add their own layout hash (engine::layout_hash over
// LayoutItem lists) next to fp.hash in their file headers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace engine {

struct LayoutItem {
  const char* name;
  std::uint32_t size;
  std::uint32_t align;
};
#define LK_LAYOUT(T)          \
  ::engine::LayoutItem {      \
#T, sizeof(T), alignof(T) \
  }

std::uint64_t layout_hash(const LayoutItem* items, std::size_t n);

struct BuildFingerprint {
  const char* version;
  const char* compiler;
  const char* build_type;
  const char* flags;
  const char* simd;
  std::string eigen;
  std::uint64_t layout;  // layouts of the engine's plain-data types (Rng, ...)
  std::uint64_t hash;    // everything above
};

const BuildFingerprint& build_fingerprint();
std::string describe(const BuildFingerprint& fp);
std::string hex64(std::uint64_t v);

// Eigen picks GEMM block sizes from the CPU cache sizes it queries at run time; different
// blockings sum in different orders. Pin them to fixed values once, before any product.
// Idempotent; called by every nets model constructor and by main().
void pin_eigen_cache_sizes();
inline constexpr std::ptrdiff_t kEigenL1 = 32 * 1024;    // x86-64-v3 parts: 32 KiB L1d
inline constexpr std::ptrdiff_t kEigenL2 = 256 * 1024;   // conservative per-core L2
inline constexpr std::ptrdiff_t kEigenL3 = 2048 * 1024;  // conservative per-core L3 share

}  // namespace engine
