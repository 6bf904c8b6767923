// fuzz-libs: loadkit_kitchen loadkit_engine loadkit_arena
// Feeds arbitrary bytes to kitchen::parse_trace: it must refuse them with a reason or accept
// them, never crash or allocate beyond the file's size. Half of the inputs get a valid
// magic, version, layout hash and checksum patched in, so the fuzzer reaches the step and
// delta validation behind the checksum. An accepted trace must serialize back to exactly
// the input bytes (the format is canonical).
#include <fuzzer/FuzzedDataProvider.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "engine/hash.h"
#include "kitchen/trace.h"
#include "kitchen/trace_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool patch = (data[0] & 1) != 0;
  std::vector<std::uint8_t> b(data + 1, data + size);
  if (patch && b.size() >= 40) {
    static const char kMagic[8] = {'L', 'K', 'T', 'R', 'A', 'C', 'E', '\0'};
    std::memcpy(b.data(), kMagic, 8);
    const std::uint32_t version = kitchen::kTraceVersion, zero = 0;
    std::memcpy(b.data() + 8, &version, 4);
    std::memcpy(b.data() + 12, &zero, 4);
    const std::uint64_t layout = kitchen::trace_layout_hash();
    std::memcpy(b.data() + 24, &layout, 8);
    const std::uint64_t sum = engine::hash_bytes(b.data(), b.size() - 8);
    std::memcpy(b.data() + b.size() - 8, &sum, 8);
  }
  kitchen::Trace t;
  std::string err;
  const bool ok = kitchen::parse_trace(b.data(), b.size(), &t, &err);
  if (!ok && err.empty()) {
    std::fprintf(stderr, "trace_load: refused without a reason\n");
    std::abort();
  }
  if (ok && kitchen::serialize_trace(t) != b) {
    std::fprintf(stderr, "trace_load: accepted trace does not serialize back to its bytes\n");
    std::abort();
  }
  return 0;
}
