// fuzz-libs: loadkit_agent loadkit_kitchen loadkit_nets loadkit_engine loadkit_arena
// Feeds bytes to agent::load_dataset (the reader behind `loadkit probe`), through a file
// since its interface is a path: it must load or throw agent::FormatError with a message,
// never crash, throw anything else or allocate by a count read from the file. With the first
// byte odd, the rest is cut into the six sections of the format (header with this build's
// magic and version, task names, sequences, tuples, frames, objects + patches) and each
// section is written with its checksum, so the fuzzer reaches the count, trailing-byte and
// index validation behind the checksums. A loaded dataset's indices are all in range.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "agent/dataset.h"
#include "agent/serialize.h"
#include "fuzz/fuzz_scratch.h"

namespace {

const std::string& temp_file() {
  static const std::string path = fuzz_scratch::path("loadkit_dataset_fuzz");
  return path;
}

void write_sections(FuzzedDataProvider& in, const std::string& path) {
  agent::Writer w;
  w.open(path);
  const std::uint32_t magic = 0x53444b4cu;  // "LKDS"
  w.pod(magic);
  w.pod(agent::kDatasetVersion);
  w.pod(in.ConsumeBool() ? std::uint32_t{32} : in.ConsumeIntegral<std::uint32_t>());
  w.pod(std::uint32_t{0});
  w.pod(in.ConsumeIntegral<std::uint64_t>());
  std::uint32_t n[5];
  for (std::uint32_t& c : n)
    c = in.ConsumeBool() ? in.ConsumeIntegralInRange<std::uint32_t>(0, 8)
                         : in.ConsumeIntegral<std::uint32_t>();
  w.bytes(n, sizeof n);
  w.section_end();
  // the remaining sections: arbitrary bytes of a fuzzed length each, sealed
  for (int s = 0; s < 6; ++s) {
    const std::vector<std::uint8_t> b =
        in.ConsumeBytes<std::uint8_t>(in.ConsumeIntegralInRange<std::size_t>(0, 4096));
    w.bytes(b.data(), b.size());
    w.section_end();
  }
  const std::vector<std::uint8_t> tail = in.ConsumeRemainingBytes<std::uint8_t>();
  w.bytes(tail.data(), tail.size());  // trailing bytes, when there are any
  w.commit();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string& path = temp_file();
  if ((data[0] & 1) != 0) {
    FuzzedDataProvider in(data + 1, size - 1);
    write_sections(in, path);
  } else {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) std::abort();
    if (size > 1 && std::fwrite(data + 1, 1, size - 1, f) != size - 1) std::abort();
    std::fclose(f);
  }
  try {
    const agent::Dataset ds = agent::load_dataset(path);
    for (const agent::Tuple& t : ds.tuples)
      if (t.before >= ds.frames.size() || t.after >= ds.frames.size()) std::abort();
    for (const agent::Frame& fr : ds.frames)
      if (static_cast<std::size_t>(fr.first_object) + fr.num_objects > ds.objects.size())
        std::abort();
    if (ds.patches.size() !=
        ds.objects.size() * static_cast<std::size_t>(ds.patch_size) * ds.patch_size)
      std::abort();
  } catch (const agent::FormatError& e) {
    if (std::string(e.what()).empty()) std::abort();
  }
  std::remove(path.c_str());
  return 0;
}
