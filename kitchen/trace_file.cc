// Trace files: the byte format of kitchen/trace.h and its validating loader (see trace_file.h).
#include "kitchen/trace_file.h"

#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include "engine/binary_io.h"
#include "engine/fingerprint.h"
#include "engine/hash.h"
#include "kitchen/step.h"

namespace kitchen {

namespace {

constexpr char kTraceMagic[8] = {'L', 'K', 'T', 'R', 'A', 'C', 'E', '\0'};
// Bytes of the fixed part of a trace step record: u8 type, u8 target, u8 flags, u8 0,
// u64 reset_seed, u64 data_hash, u64 obs_hash, u32 delta length.
constexpr std::size_t kStepRecordBytes = 4 + 8 + 8 + 8 + 4;

// the one binary I/O layer: little-endian byte writer, bounds-checked reader
using Writer = engine::ByteWriter;
using Reader = engine::ByteReader;

}  // namespace

void put_trace_header(engine::ByteWriter& w, const TraceHeader& h) {
  w.pod(h.fingerprint);
  w.pod(h.layout);
  w.pod(static_cast<std::uint8_t>(h.task));
  w.pod(static_cast<std::uint8_t>(h.cfg.visibility));
  w.pod(h.observe);
  w.pod(static_cast<std::uint8_t>(h.policy));
  w.pod(static_cast<std::int32_t>(h.cfg.max_steps));
  w.pod(h.cfg.step_penalty);
  w.pod(h.cfg.success_reward);
  w.pod(h.patch_size);
  w.pod(h.seed);
  w.bytes(h.producer, sizeof h.producer);
}

namespace {
bool bad(std::string* err, const std::string& why) {
  if (err != nullptr) *err = why;
  return false;
}
}  // namespace

// The u32 after the version in traces and episode logs: KitchenConfig settings added after
// the format, each a bit whose 0 is the behaviour files had before it existed (so those
// files read unchanged and default configs write the same bytes). Unknown bits are refused.
namespace {
constexpr std::uint32_t kCfgContinueAfterSuccess = 1;  // !KitchenConfig::end_on_success
// bits 1-4: KitchenConfig::layout - kFirstLayout (files from before layouts hold 0: layout 1)
constexpr int kCfgLayoutShift = 1;
constexpr std::uint32_t kCfgLayoutBits = 0xFu << kCfgLayoutShift;
constexpr std::uint32_t kCfgKnownBits = kCfgContinueAfterSuccess | kCfgLayoutBits;
}  // namespace

std::uint32_t trace_config_flags(const KitchenConfig& c) {
  const auto layout = static_cast<std::uint32_t>(c.layout - kFirstLayout) << kCfgLayoutShift;
  return (c.end_on_success ? 0u : kCfgContinueAfterSuccess) | (layout & kCfgLayoutBits);
}

bool apply_trace_config_flags(std::uint32_t flags, KitchenConfig* c, std::string* err) {
  if ((flags & ~kCfgKnownBits) != 0)
    return bad(err, "unknown kitchen config flags " + std::to_string(flags));
  const int layout = kFirstLayout + static_cast<int>((flags & kCfgLayoutBits) >> kCfgLayoutShift);
  if (!valid_layout(layout)) return bad(err, layout_error(layout));
  c->end_on_success = (flags & kCfgContinueAfterSuccess) == 0;
  c->layout = layout;
  return true;
}

bool get_trace_header(engine::ByteReader& r, TraceHeader* h, std::string* err) {
  std::uint8_t task, vis, observe, policy;
  std::int32_t max_steps;
  r.pod(&h->fingerprint);
  r.pod(&h->layout);
  r.pod(&task);
  r.pod(&vis);
  r.pod(&observe);
  r.pod(&policy);
  r.pod(&max_steps);
  r.pod(&h->cfg.step_penalty);
  r.pod(&h->cfg.success_reward);
  r.pod(&h->patch_size);
  r.pod(&h->seed);
  r.bytes(h->producer, sizeof h->producer);
  if (!r.ok) return bad(err, "truncated header");
  if (h->layout != trace_layout_hash())
    return bad(err, "layout " + engine::hex64(h->layout) + " differs from this build's " +
                        engine::hex64(trace_layout_hash()));
  if (task >= kNumTasks) return bad(err, "unknown task id " + std::to_string(task));
  if (vis > 2) return bad(err, "bad visibility mode " + std::to_string(vis));
  if (observe > 1) return bad(err, "bad observe flag");
  if (policy > 3) return bad(err, "bad policy kind " + std::to_string(policy));
  if (vis != static_cast<std::uint8_t>(Visibility::Geometric) && observe == 0)
    return bad(err, "rendered visibility needs observe");
  if (max_steps < 1 || max_steps > static_cast<std::int32_t>(kMaxTraceSteps))
    return bad(err, "max_steps out of range");
  if (!std::isfinite(h->cfg.step_penalty) || !std::isfinite(h->cfg.success_reward))
    return bad(err, "non-finite reward settings");
  if (h->patch_size != kPatchSmall && h->patch_size != kPatchLarge)
    return bad(err, "bad patch size " + std::to_string(h->patch_size));
  if (h->producer[kTraceProducerBytes - 1] != '\0') return bad(err, "unterminated producer");
  h->task = static_cast<TaskId>(task);
  h->cfg.visibility = static_cast<Visibility>(vis);
  h->observe = observe;
  h->policy = static_cast<TracePolicy>(policy);
  h->cfg.max_steps = max_steps;
  return true;
}

std::size_t trace_header_bytes() {
  std::vector<std::uint8_t> out;
  Writer w{out};
  put_trace_header(w, TraceHeader{});
  return out.size();
}

std::vector<std::uint8_t> serialize_trace(const Trace& t) {
  std::vector<std::uint8_t> out;
  out.reserve(256 + t.steps.size() * kStepRecordBytes + t.deltas.size());
  Writer w{out};
  w.bytes(kTraceMagic, sizeof kTraceMagic);
  w.pod(kTraceVersion);
  w.pod(trace_config_flags(t.header.cfg));
  put_trace_header(w, t.header);
  w.pod(t.initial_data_hash);
  w.pod(t.initial_obs_hash);
  w.pod(static_cast<std::uint32_t>(t.steps.size()));
  auto put_delta = [&](std::size_t k) {
    const std::uint32_t b = t.delta_begin[k], e = t.delta_begin[k + 1];
    w.pod(e - b);
    w.bytes(t.deltas.data() + b, e - b);
  };
  put_delta(0);
  for (std::size_t k = 0; k < t.steps.size(); ++k) {
    const TraceStep& s = t.steps[k];
    w.pod(s.action.type);
    w.pod(s.action.target);
    w.pod(s.flags);
    w.pod(std::uint8_t{0});
    w.pod(s.reset_seed);
    w.pod(s.data_hash);
    w.pod(s.obs_hash);
    put_delta(k + 1);
  }
  const std::uint64_t sum = engine::hash_bytes(out.data(), out.size());
  w.pod(sum);
  return out;
}

void save_trace(const Trace& t, const std::string& path) {
  engine::write_file_atomic(path, serialize_trace(t));
}

bool parse_trace(const std::uint8_t* bytes, std::size_t size, Trace* out, std::string* err) {
  constexpr std::size_t kMinBytes = sizeof kTraceMagic + 8 + 8;
  if (size < kMinBytes) return bad(err, "not a loadkit trace (too short)");
  if (size > kMaxTraceFileBytes) return bad(err, "trace larger than the cap");
  if (std::memcmp(bytes, kTraceMagic, sizeof kTraceMagic) != 0)
    return bad(err, "not a loadkit trace (bad magic)");
  std::uint64_t sum;
  std::memcpy(&sum, bytes + size - 8, 8);
  if (engine::hash_bytes(bytes, size - 8) != sum) return bad(err, "checksum mismatch (corrupt)");
  Reader r{bytes, size - 8, sizeof kTraceMagic};
  std::uint32_t version, cfg_flags;
  r.pod(&version);
  r.pod(&cfg_flags);
  if (!r.ok) return bad(err, "truncated header");
  if (version != kTraceVersion)
    return bad(err, "trace version " + std::to_string(version) + ", this build reads " +
                        std::to_string(kTraceVersion));
  Trace t;
  if (!apply_trace_config_flags(cfg_flags, &t.header.cfg, err)) return false;
  if (!get_trace_header(r, &t.header, err)) return false;
  std::uint32_t n;
  r.pod(&t.initial_data_hash);
  r.pod(&t.initial_obs_hash);
  r.pod(&n);
  if (!r.ok) return bad(err, "truncated header");
  // refuse counts the remaining bytes cannot hold before reserving anything
  if (n > kMaxTraceSteps) return bad(err, "step count " + std::to_string(n) + " over the cap");
  if (static_cast<std::uint64_t>(n) * kStepRecordBytes + 4 > r.remaining())
    return bad(err, "step count larger than the file");
  t.steps.reserve(n);
  t.delta_begin.reserve(n + 2);
  t.deltas.reserve(r.remaining());
  t.delta_begin.push_back(0);
  auto get_delta = [&]() {
    std::uint32_t len;
    if (!r.pod(&len) || len > r.remaining()) return false;
    const std::size_t at = t.deltas.size();
    t.deltas.resize(at + len);
    if (!r.bytes(t.deltas.data() + at, len)) return false;
    t.delta_begin.push_back(static_cast<std::uint32_t>(t.deltas.size()));
    return true;
  };
  if (!get_delta()) return bad(err, "truncated initial state");
  for (std::uint32_t k = 0; k < n; ++k) {
    TraceStep s{};
    std::uint8_t zero;
    r.pod(&s.action.type);
    r.pod(&s.action.target);
    r.pod(&s.flags);
    r.pod(&zero);
    r.pod(&s.reset_seed);
    r.pod(&s.data_hash);
    r.pod(&s.obs_hash);
    if (!r.ok) return bad(err, "truncated at step " + std::to_string(k + 1));
    if ((s.flags & ~kStepReset) != 0 || zero != 0)
      return bad(err, "bad flags at step " + std::to_string(k + 1));
    t.steps.push_back(s);
    if (!get_delta()) return bad(err, "truncated delta at step " + std::to_string(k + 1));
  }
  if (r.remaining() != 0) return bad(err, "trailing bytes after the last step");
  // the deltas must rebuild states with exactly the recorded hashes
  Data ref;
  clear(ref);
  for (std::size_t k = 0; k <= n; ++k) {
    if (!apply_delta(t, k, ref)) return bad(err, "malformed delta at step " + std::to_string(k));
    const std::uint64_t want = k == 0 ? t.initial_data_hash : t.steps[k - 1].data_hash;
    if (hash(ref) != want)
      return bad(err, "state delta does not match its hash at step " + std::to_string(k));
  }
  *out = std::move(t);
  return true;
}

bool load_trace(const std::string& path, Trace* out, std::string* err) {
  std::vector<std::uint8_t> bytes;
  if (!engine::read_file_capped(path, kMaxTraceFileBytes, &bytes, err)) return false;
  if (!parse_trace(bytes.data(), bytes.size(), out, err)) {
    if (err != nullptr) *err = path + ": " + *err;
    return false;
  }
  return true;
}

}  // namespace kitchen
