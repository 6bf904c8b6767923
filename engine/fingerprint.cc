#include "engine/fingerprint.h"

#include <Eigen/Core>
#include <cstdio>

#include "engine/build_info.h"
#include "engine/hash.h"
#include "engine/rng.h"

namespace engine {

namespace {
const char* simd_level() {
#if defined(__AVX512F__)
  return "avx512f";
#elif defined(__AVX2__) && defined(__FMA__)
  return "x86-64-v3 (avx2 fma)";
#elif defined(__SSE4_2__)
  return "x86-64-v2 (sse4.2)";
#else
  return "baseline";
#endif
}
}  // namespace

std::uint64_t layout_hash(const LayoutItem* items, std::size_t n) {
  Hasher h(0x4C41594F5554ull);
  for (std::size_t i = 0; i < n; ++i) {
    for (const char* c = items[i].name; *c; ++c) h.add(c, 1);
    h.add_pod(items[i].size);
    h.add_pod(items[i].align);
  }
  return h.finish();
}

const BuildFingerprint& build_fingerprint() {
  static const BuildFingerprint fp = [] {
    BuildFingerprint f;
    f.version = LOADKIT_VERSION;
    f.compiler = LOADKIT_COMPILER;
    f.build_type = LOADKIT_BUILD_TYPE;
    f.flags = LOADKIT_FLAGS;
    f.simd = simd_level();
    char eig[32];
    std::snprintf(eig, sizeof eig, "%d.%d.%d", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION,
                  EIGEN_MINOR_VERSION);
    f.eigen = eig;
    const LayoutItem items[] = {LK_LAYOUT(Rng), LK_LAYOUT(float), LK_LAYOUT(double),
                                LK_LAYOUT(void*), LK_LAYOUT(long double)};
    f.layout = layout_hash(items, sizeof items / sizeof items[0]);
    Hasher h(0x46494E47455250ull);
    for (const char* s : {f.version, f.compiler, f.build_type, f.flags, f.simd, f.eigen.c_str()})
      for (const char* c = s; *c; ++c) h.add(c, 1);
    h.add_pod(f.layout);
    f.hash = h.finish();
    return f;
  }();
  return fp;
}

std::string hex64(std::uint64_t v) {
  char buf[19];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string describe(const BuildFingerprint& fp) {
  std::string s;
  s += "loadkit " + std::string(fp.version) + "\n";
  s += "fingerprint " + hex64(fp.hash) + "\n";
  s += "compiler    " + std::string(fp.compiler) + "\n";
  s += "build type  " + std::string(fp.build_type) + "\n";
  s += "flags       " + std::string(fp.flags) + "\n";
  s += "simd        " + std::string(fp.simd) + "\n";
  s += "eigen       " + fp.eigen + "\n";
  s += "layout      " + hex64(fp.layout) + "\n";
  return s;
}

void pin_eigen_cache_sizes() {
  Eigen::setCpuCacheSizes(kEigenL1, kEigenL2, kEigenL3);
}

}  // namespace engine
