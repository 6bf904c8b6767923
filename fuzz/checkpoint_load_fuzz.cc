// fuzz-libs: loadkit_nets loadkit_engine loadkit_arena
// Feeds arbitrary bytes to nets::load_checkpoint (via a temporary file) for a small view
// (two parameter sets, one with Adam state, two RNGs): it must either load or throw
// nets::CheckpointError with a message, never crash, throw anything else or allocate by a
// size read from the file. With the first byte odd, the input gets this binary's magic,
// version, fingerprint, layout, config hash, file size and checksum patched in, so the
// fuzzer reaches the set-level validation behind them.
#include <fuzzer/FuzzedDataProvider.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "engine/hash.h"
#include "nets/checkpoint.h"
#include "nets/layers.h"
#include "nets/params.h"

namespace {

struct View {
  nets::Params a, b;
  nets::AdamState adam;
  engine::Rng r1, r2;
  nets::CheckpointView v;
  std::string path;
  std::vector<std::uint8_t> reference;  // a valid checkpoint of this view
};

View& view() {
  static View* w = [] {
    auto* x = new View;
    nets::make_linear(x->a, 4, 3, "fuzz.a");
    nets::make_linear(x->b, 2, 2, "fuzz.b");
    nets::finalize(x->a);
    nets::finalize(x->b);
    x->v.config_hash = 0x1234;
    x->v.sets.push_back({"online", &x->a, &x->adam});
    x->v.sets.push_back({"target", &x->b, nullptr});
    x->v.rngs.push_back(&x->r1);
    x->v.rngs.push_back(&x->r2);
    x->path = "/tmp/loadkit_checkpoint_fuzz." + std::to_string(getpid()) + ".bin";
    nets::save_checkpoint(x->path, x->v);
    std::FILE* f = std::fopen(x->path.c_str(), "rb");
    if (f == nullptr) std::abort();
    std::uint8_t buf[4096];
    std::size_t got;
    while ((got = std::fread(buf, 1, sizeof buf, f)) > 0)
      x->reference.insert(x->reference.end(), buf, buf + got);
    std::fclose(f);
    std::atexit([] { std::remove(view().path.c_str()); });
    return x;
  }();
  return *w;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  View& w = view();
  std::vector<std::uint8_t> b(data + 1, data + size);
  constexpr std::size_t kPatched = 48;  // magic .. config_hash of the header
  if ((data[0] & 1) != 0 && b.size() >= kPatched + 8) {
    std::memcpy(b.data(), w.reference.data(), 12);            // magic, version
    std::memcpy(b.data() + 24, w.reference.data() + 24, 24);  // fingerprint, layout, config
    const std::uint64_t file_size = b.size();
    std::memcpy(b.data() + 16, &file_size, 8);
    const std::uint64_t sum = engine::hash_bytes(b.data(), b.size() - 8);
    std::memcpy(b.data() + b.size() - 8, &sum, 8);
  }
  std::FILE* f = std::fopen(w.path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (!b.empty() && std::fwrite(b.data(), 1, b.size(), f) != b.size()) std::abort();
  std::fclose(f);
  try {
    nets::load_checkpoint(w.path, w.v);
  } catch (const nets::CheckpointError& e) {
    if (std::strlen(e.what()) == 0) std::abort();
  }
  return 0;
}
