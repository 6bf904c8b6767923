// fuzz-libs: loadkit_arena
// Fuzzes arena::Arena with arbitrary sequences of alloc / mark / release: every block is
// 64-byte aligned, blocks never overlap, an overflow is thrown exactly when the request
// does not fit and leaves the arena unchanged, and the high-water mark never decreases.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstdint>
#include <cstdlib>
#include <vector>

#include "arena/arena.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const std::size_t capacity = in.ConsumeIntegralInRange<std::size_t>(64, 1 << 16);
  arena::Arena a(capacity, "fuzz");
  std::vector<std::size_t> marks;
  std::size_t high = 0;
  while (in.remaining_bytes() > 0) {
    switch (in.ConsumeIntegralInRange<int>(0, 2)) {
      case 0: {
        const std::size_t n = in.ConsumeIntegralInRange<std::size_t>(0, capacity + 128);
        const std::size_t before = a.used();
        const std::size_t start = (before + arena::kAlign - 1) / arena::kAlign * arena::kAlign;
        const bool fits = start <= a.capacity() && n <= a.capacity() - start;
        try {
          char* p = LK_ALLOC(a, char, n);
          if (!fits || reinterpret_cast<std::uintptr_t>(p) % arena::kAlign != 0) std::abort();
          if (p < reinterpret_cast<const char*>(a.base()) + before) std::abort();  // overlap
          for (std::size_t k = 0; k < n; ++k) p[k] = static_cast<char>(k);
        } catch (const arena::ArenaOverflow&) {
          if (fits || a.used() != before) std::abort();
        }
        break;
      }
      case 1:
        marks.push_back(a.mark());
        break;
      case 2:
        if (!marks.empty()) {
          a.release(marks.back());
          if (a.used() != marks.back()) std::abort();
          marks.pop_back();
        }
        break;
    }
    if (a.high_water() < high || a.used() > a.capacity()) std::abort();
    high = a.high_water();
  }
  return 0;
}
