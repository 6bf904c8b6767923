// fuzz-libs: loadkit_python_core
// Feeds bytes to python::set_state (python/src/env_core.h), the reader behind the Python
// package's `env.set_state(bytes)`: it must accept them or throw python::StateError with one
// line, never crash and never change the environment when it refuses. First byte even: the
// rest is the state as given. Odd: a real state of this build (a fill-cup or slice-bread
// kitchen after a reset and a few random steps, chosen by the next bytes) with the input's
// edits applied, (offset, byte) pairs or a copied run of bytes, and its checksum resealed,
// so the checks of the kitchen state behind the checksum are reached. An accepted state is
// exact (get_state gives back the bytes fed) and steps and draws without fault.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "engine/hash.h"
#include "python/src/env_core.h"

namespace {

constexpr std::uint64_t kStateHashSeed = 0x4C4B5354415445ull;  // env_core.cc: "LKSTATE"
constexpr int kEnvs = 2;
constexpr int kRefsPerEnv = 4;
constexpr int kRefSteps[kRefsPerEnv] = {0, 4, 40, 160};  // a fresh kitchen .. a busy one

// Random actions that favour interactions with what is in view, so references hold held,
// opened, sliced or filled objects.
int pick_action(python::EnvCore& e, std::uint64_t* s) {
  const std::uint64_t r = engine::splitmix64(*s);
  *s = r;
  const int visible = e.obs->num_visible;
  if (visible == 0 || (r & 1)) return static_cast<int>((r >> 8) % kitchen::kNumNavActions);
  const int k = static_cast<int>((r >> 16) % static_cast<std::uint64_t>(visible));
  const int j = static_cast<int>((r >> 24) % kitchen::kNumInteractions);
  return kitchen::kNumNavActions + kitchen::kNumInteractions * k + j;
}

struct Fixture {
  python::EnvCore env[kEnvs];
  std::vector<std::uint8_t> ref[kEnvs][kRefsPerEnv];
};

Fixture& fixture() {
  static Fixture* f = [] {
    auto* x = new Fixture;
    const kitchen::TaskId tasks[kEnvs] = {kitchen::TaskId::FillCup, kitchen::TaskId::SliceBread};
    for (int t = 0; t < kEnvs; ++t) {
      python::EnvCore& e = x->env[t];
      python::core_init(e, {tasks[t], kitchen::kPatchSmall, 500});
      python::core_reset(e, 11 + static_cast<std::uint64_t>(t));
      std::uint64_t s = 5;
      int done = 0;
      for (int k = 0; k < kRefsPerEnv; ++k) {
        for (; done < kRefSteps[k]; ++done) {
          if (e.over) python::core_reset_next(e);
          python::core_step(e, pick_action(e, &s));
        }
        x->ref[t][k] = python::get_state(e);
      }
      // a real state is always accepted (a refusal here is a check that is too strict)
      for (const std::vector<std::uint8_t>& r : x->ref[t]) python::set_state(e, r.data(), r.size());
    }
    return x;
  }();
  return *f;
}

void reseal(std::vector<std::uint8_t>& b) {
  if (b.size() < 8) return;
  const std::uint64_t sum = engine::hash_bytes(b.data(), b.size() - 8, kStateHashSeed);
  std::memcpy(b.data() + b.size() - 8, &sum, 8);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  Fixture& fx = fixture();
  FuzzedDataProvider in(data + 1, size - 1);
  const bool forge = (data[0] & 1) != 0;
  const int t = forge ? in.ConsumeIntegralInRange<int>(0, kEnvs - 1) : (data[0] >> 1) % kEnvs;
  python::EnvCore& e = fx.env[t];
  std::vector<std::uint8_t> bytes;
  if (!forge) {
    bytes = in.ConsumeRemainingBytes<std::uint8_t>();
  } else {
    bytes = fx.ref[t][in.ConsumeIntegralInRange<int>(0, kRefsPerEnv - 1)];
    if (in.ConsumeBool()) {  // a copied run of bytes at an offset
      const std::size_t at = in.ConsumeIntegralInRange<std::size_t>(0, bytes.size() - 1);
      const std::vector<std::uint8_t> run = in.ConsumeBytes<std::uint8_t>(bytes.size() - at);
      if (!run.empty()) std::memcpy(bytes.data() + at, run.data(), run.size());
    }
    while (in.remaining_bytes() >= 3) {  // (offset, byte) edits
      const std::size_t at = in.ConsumeIntegralInRange<std::size_t>(0, bytes.size() - 1);
      bytes[at] = in.ConsumeIntegral<std::uint8_t>();
    }
    reseal(bytes);
  }
  const std::vector<std::uint8_t> before = python::get_state(e);
  try {
    python::set_state(e, bytes.data(), bytes.size());
  } catch (const python::StateError& err) {
    const std::string msg = err.what();
    if (msg.empty() || msg.find('\n') != std::string::npos) std::abort();
    if (python::get_state(e) != before) std::abort();  // a refusal changes nothing
    return 0;
  }
  if (python::get_state(e) != bytes) std::abort();
  // an accepted state steps and draws: a few actions, as the package would send them
  std::uint64_t s = bytes.size() > 64 ? bytes[60] : 1;
  for (int k = 0; k < 4 && e.started && !e.over; ++k) python::core_step(e, pick_action(e, &s));
  python::set_state(e, before.data(), before.size());  // the next input starts from a reference
  return 0;
}
