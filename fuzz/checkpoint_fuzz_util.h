// Shared by the run-checkpoint fuzz targets: a reference run made once per process, the
// checksummed sections of a file found by their trailing XXH64, and inputs turned into
// checkpoint files (raw bytes, or byte edits of the reference with every section resealed
// so the validation behind the checksums is reached).
#pragma once

#include <fuzzer/FuzzedDataProvider.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "agent/run.h"
#include "agent/run_checkpoint.h"
#include "agent/serialize.h"
#include "agent/slim_checkpoint.h"
#include "agent/train.h"
#include "engine/hash.h"
#include "fuzz/fuzz_scratch.h"
#include "tests/agent/sealed_sections.h"
#include "tests/agent/tiny_config.h"

namespace checkpoint_fuzz {

inline std::string scratch_dir() {
  return fuzz_scratch::path("loadkit_ckpt_fuzz");
}

inline std::vector<std::uint8_t> file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(f), {});
}

inline void put_file(const std::string& path, const std::vector<std::uint8_t>& b) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// The sections of a file, found by their trailing XXH64, and resealed after an edit.
using agent_test::reseal;
using agent_test::section_begin;
using agent_test::section_ends;

// A tiny run (fill-cup, oracle agent, 200 steps, two evaluations, 1024-frame buffers) and
// its slim copy, made once in a scratch directory.
struct Reference {
  std::string dir;
  std::vector<std::uint8_t> full, slim;
  std::vector<std::size_t> full_ends, slim_ends;
};

inline const Reference& reference() {
  static const Reference* ref = [] {
    auto* r = new Reference;
    r->dir = scratch_dir();
    std::filesystem::remove_all(r->dir);
    std::filesystem::create_directories(r->dir);
    agent::TrainConfig c = agent_test::tiny_train_config("oracle", r->dir + "/run");
    c.seed = 2;
    c.steps = 200;
    c.eval_every = 100;
    c.update_every = 8;
    agent::train(c);
    agent::slim_checkpoint(r->dir + "/run", r->dir + "/slim");
    r->full = file_bytes(r->dir + "/run/checkpoint.bin");
    r->slim = file_bytes(r->dir + "/slim/checkpoint.bin");
    r->full_ends = section_ends(r->full);
    r->slim_ends = section_ends(r->slim);
    // the input's run directory: the reference's log beside the fuzzed checkpoint
    std::filesystem::create_directories(r->dir + "/in");
    std::filesystem::copy_file(r->dir + "/slim/episodes.bin", r->dir + "/in/episodes.bin");
    std::atexit([] { std::filesystem::remove_all(reference().dir); });
    return r;
  }();
  return *ref;
}

// The bytes of the checkpoint to load: odd first byte, the reference with up to 16 byte
// edits (each at an offset within a section, drawn section first so the small header and
// state sections are hit as often as the large ones), a possible cut or extension, all
// sections resealed; even, the input itself.
inline std::vector<std::uint8_t> checkpoint_bytes(const std::uint8_t* data, std::size_t size,
                                                  const std::vector<std::uint8_t>& ref,
                                                  const std::vector<std::size_t>& ends) {
  if ((data[0] & 1) == 0) return std::vector<std::uint8_t>(data + 1, data + size);
  FuzzedDataProvider in(data + 1, size - 1);
  std::vector<std::uint8_t> b = ref;
  const int edits = in.ConsumeIntegralInRange<int>(0, 16);
  for (int k = 0; k < edits && !ends.empty(); ++k) {
    const std::size_t s = in.ConsumeIntegralInRange<std::size_t>(0, ends.size() - 1);
    const std::size_t begin = section_begin(ends, s), end = ends[s];
    const std::size_t at = in.ConsumeIntegralInRange<std::size_t>(begin, end - 1);
    const int width = in.ConsumeIntegralInRange<int>(1, 8);
    for (int i = 0; i < width && at + i < end; ++i) b[at + i] = in.ConsumeIntegral<std::uint8_t>();
  }
  switch (in.ConsumeIntegralInRange<int>(0, 7)) {  // 0 (no data left): the length stays
    case 6:
      b.resize(in.ConsumeIntegralInRange<std::size_t>(0, b.size()));
      break;
    case 7:
      for (int i = in.ConsumeIntegralInRange<int>(1, 64); i > 0; --i) b.push_back(0);
      break;
    default:
      break;
  }
  reseal(b, ends);
  return b;
}

// Loads `bytes` as IN/checkpoint.bin: it must load or be refused with agent::FormatError
// (one line); std::invalid_argument (a configuration refused by validate) counts as a
// refusal too. Anything else aborts. LOADKIT_FUZZ_VERBOSE=1 prints each verdict.
inline void load(const std::vector<std::uint8_t>& bytes) {
  const Reference& ref = reference();
  put_file(ref.dir + "/in/checkpoint.bin", bytes);
  static const bool verbose = std::getenv("LOADKIT_FUZZ_VERBOSE") != nullptr;
  std::string verdict = "loaded";
  try {
    agent::Run run;
    agent::LoadedRun loaded;
    agent::load_run(run, ref.dir + "/in", false, loaded);
  } catch (const agent::FormatError& e) {
    verdict = e.what();
    if (verdict.empty() || verdict.find('\n') != std::string::npos) std::abort();
  } catch (const std::invalid_argument& e) {
    verdict = e.what();
    if (verdict.empty()) std::abort();
  }
  if (verbose) std::fprintf(stderr, "%zu bytes: %s\n", bytes.size(), verdict.c_str());
}

}  // namespace checkpoint_fuzz
