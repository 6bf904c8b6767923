// fuzz-libs: loadkit_agent loadkit_kitchen loadkit_nets loadkit_engine loadkit_arena
// Feeds arbitrary bytes to agent::parse_episode_log (the reader behind `train --resume`,
// `slim` and `replay RUN --episode K`): it must refuse them with a reason or accept them,
// never crash or allocate by a count read from the input. With the first byte odd, the
// input gets this build's log header patched in and every record's two checksums resealed,
// so the fuzzer reaches the index, kind, count and action checks behind them. An accepted
// log accounts for every byte: its header, complete records in index order, then at most
// one torn record.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "agent/episode_log.h"
#include "engine/hash.h"
#include "kitchen/trace_file.h"

namespace {

// This build's log header, from a log the writer itself created.
const std::vector<std::uint8_t>& valid_header() {
  static const std::vector<std::uint8_t> h = [] {
    agent::EpisodeLogHeader lh;
    lh.kitchen = kitchen::trace_header(kitchen::TaskId::FillCup, {}, 0);
    std::snprintf(lh.agent, sizeof lh.agent, "load");
    std::snprintf(lh.preset, sizeof lh.preset, "tiny");
    std::vector<std::uint8_t> bytes;
    engine::ByteWriter w{bytes};
    const char magic[8] = {'L', 'K', 'E', 'P', 'L', 'O', 'G', '\0'};
    w.bytes(magic, 8);
    w.pod(agent::kEpisodeLogVersion);
    w.pod(kitchen::trace_config_flags(lh.kitchen.cfg));
    kitchen::put_trace_header(w, lh.kitchen);
    w.bytes(lh.agent, sizeof lh.agent);
    w.bytes(lh.preset, sizeof lh.preset);
    w.pod(engine::hash_bytes(bytes.data(), bytes.size()));
    return bytes;
  }();
  return h;
}

// Reseals records in place: magic, head checksum and whole-record checksum of each record
// whose count fits in what is left (the count is taken modulo 64 to keep records short).
void reseal_records(std::vector<std::uint8_t>& b, std::size_t at) {
  constexpr std::size_t kFixed = agent::kEpisodeRecordFixedBytes;
  for (std::uint32_t k = 0; at + kFixed <= b.size(); ++k) {
    const std::uint32_t magic = 0x33455045u;
    std::memcpy(b.data() + at, &magic, 4);
    if (b[at + 16] & 1) std::memcpy(b.data() + at + 4, &k, 4);  // mostly the right index
    std::uint32_t count;
    std::memcpy(&count, b.data() + at + 12, 4);
    if (count > 64) {
      count %= 64;
      std::memcpy(b.data() + at + 12, &count, 4);
    }
    const std::uint64_t hs = engine::hash_bytes(b.data() + at, kFixed - 8);
    std::memcpy(b.data() + at + kFixed - 8, &hs, 8);
    const std::size_t body = kFixed + 2 * static_cast<std::size_t>(count);
    if (at + body + 8 > b.size()) return;
    const std::uint64_t sum = engine::hash_bytes(b.data() + at, body);
    std::memcpy(b.data() + at + body, &sum, 8);
    at += body + 8;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::vector<std::uint8_t> b(data + 1, data + size);
  if ((data[0] & 1) != 0) {
    const std::vector<std::uint8_t>& h = valid_header();
    if (b.size() < h.size()) b.resize(h.size());
    std::memcpy(b.data(), h.data(), h.size());
    reseal_records(b, h.size());
  }
  agent::EpisodeLogContents c;
  std::string err;
  const bool ok = agent::parse_episode_log(b.data(), b.size(), &c, &err);
  if (!ok && err.empty()) {
    std::fprintf(stderr, "episode_log: refused without a reason\n");
    std::abort();
  }
  if (ok) {
    std::uint64_t bytes = valid_header().size();
    for (std::size_t k = 0; k < c.episodes.size(); ++k) {
      if (c.episodes[k].index != k || c.episodes[k].actions.size() > agent::kMaxEpisodeActions) {
        std::fprintf(stderr, "episode_log: record %zu accepted out of order or over the cap\n", k);
        std::abort();
      }
      bytes += agent::kEpisodeRecordFixedBytes + 2 * c.episodes[k].actions.size() + 8;
    }
    if (bytes != c.valid_bytes || c.valid_bytes + c.torn_bytes != b.size()) {
      std::fprintf(stderr, "episode_log: accepted bytes do not add up\n");
      std::abort();
    }
  }
  return 0;
}
