// Trace recording, the byte format and its validating loader.
#include "kitchen/trace.h"

#include <cmath>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>

#include "arena/arena.h"
#include "engine/binary_io.h"
#include "engine/fingerprint.h"
#include "engine/hash.h"
#include "kitchen/scenarios.h"
#include "kitchen/solver.h"
#include "kitchen/step.h"

namespace kitchen {

static_assert(sizeof(Data) < (1u << 31), "delta offsets are u32");

namespace {

constexpr char kTraceMagic[8] = {'L', 'K', 'T', 'R', 'A', 'C', 'E', '\0'};
// Bytes of the fixed part of a trace step record: u8 type, u8 target, u8 flags, u8 0,
// u64 reset_seed, u64 data_hash, u64 obs_hash, u32 delta length.
constexpr std::size_t kStepRecordBytes = 4 + 8 + 8 + 8 + 4;
// Runs closer than this are merged: a run header costs 8 bytes.
constexpr std::size_t kMergeGap = 8;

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
constexpr std::uint32_t kCfgKnownBits = kCfgContinueAfterSuccess;
}  // namespace

std::uint32_t trace_config_flags(const KitchenConfig& c) {
  return c.end_on_success ? 0u : kCfgContinueAfterSuccess;
}

bool apply_trace_config_flags(std::uint32_t flags, KitchenConfig* c, std::string* err) {
  if ((flags & ~kCfgKnownBits) != 0)
    return bad(err, "unknown kitchen config flags " + std::to_string(flags));
  c->end_on_success = (flags & kCfgContinueAfterSuccess) == 0;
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
  if (vis > 1) return bad(err, "bad visibility mode " + std::to_string(vis));
  if (observe > 1) return bad(err, "bad observe flag");
  if (policy > 3) return bad(err, "bad policy kind " + std::to_string(policy));
  if (vis == static_cast<std::uint8_t>(Visibility::Rendered) && observe == 0)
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

namespace {

// Appends the runs where cur differs from prev.
void encode_delta(const Data& prev, const Data& cur, std::vector<std::uint8_t>& out) {
  const auto* a = reinterpret_cast<const std::uint8_t*>(&prev);
  const auto* b = reinterpret_cast<const std::uint8_t*>(&cur);
  const std::size_t n = sizeof(Data);
  std::size_t i = 0;
  while (i < n) {
    if (a[i] == b[i]) {
      ++i;
      continue;
    }
    std::size_t end = i + 1;  // exclusive end of the run
    std::size_t j = end;
    while (j < n) {
      if (a[j] != b[j]) {
        end = ++j;
      } else if (j - end >= kMergeGap) {
        break;
      } else {
        ++j;
      }
    }
    const auto off = static_cast<std::uint32_t>(i), len = static_cast<std::uint32_t>(end - i);
    Writer w{out};
    w.pod(off);
    w.pod(len);
    w.bytes(b + i, len);
    i = end;
  }
}

bool apply_runs(const std::uint8_t* p, std::size_t size, Data& ref) {
  auto* dst = reinterpret_cast<std::uint8_t*>(&ref);
  Reader r{p, size};
  std::uint64_t min_next = 0;
  while (r.remaining() > 0) {
    std::uint32_t off, len;
    if (!r.pod(&off) || !r.pod(&len)) return false;
    if (len == 0 || off < min_next || static_cast<std::uint64_t>(off) + len > sizeof(Data))
      return false;
    if (!r.bytes(dst + off, len)) return false;
    min_next = static_cast<std::uint64_t>(off) + len;
  }
  return true;
}

}  // namespace

const char* trace_policy_name(TracePolicy p) {
  switch (p) {
    case TracePolicy::Random:
      return "random";
    case TracePolicy::Scripted:
      return "scripted";
    case TracePolicy::Checkpoint:
      return "checkpoint";
    case TracePolicy::Agent:
      return "agent";
  }
  return "?";
}

std::uint64_t trace_layout_hash() {
  const engine::LayoutItem items[] = {
#define LK_X(name, T) engine::LayoutItem{#name, sizeof(T), alignof(T)},
      LK_OBJECT_FIELDS(LK_X) LK_SCALAR_FIELDS(LK_X)
#undef LK_X
          LK_LAYOUT(Data),
      LK_LAYOUT(Observation),
      LK_LAYOUT(Action),
      engine::LayoutItem{"kMaxObjects", kMaxObjects, 0},
      engine::LayoutItem{"kMaxVisible", kMaxVisible, 0},
      engine::LayoutItem{"kTraceVersion", kTraceVersion, 0},
  };
  return engine::layout_hash(items, sizeof items / sizeof items[0]);
}

TraceHeader trace_header(TaskId task, const KitchenConfig& cfg, std::uint64_t seed) {
  TraceHeader h{};
  h.task = task;
  h.cfg = cfg;
  h.patch_size = kPatchSmall;
  h.observe = 1;
  h.policy = TracePolicy::Random;
  h.seed = seed;
  h.fingerprint = engine::build_fingerprint().hash;
  h.layout = trace_layout_hash();
  return h;
}

std::uint64_t observation_hash(const Observation& o) {
  engine::Hasher h;
  h.add(o.ego, sizeof o.ego);
  h.add_pod(o.num_visible);
  h.add_pod(o.patch_size);
  h.add(o.box, sizeof o.box);
  h.add(o.patches, sizeof o.patches);
  h.add(o.loc, sizeof o.loc);
  h.add(o.oracle, sizeof o.oracle);
  h.add(o.ids, sizeof o.ids);
  h.add(o.pixels, sizeof o.pixels);
  return h.finish();
}

// ---- recording ----

TraceRecorder::TraceRecorder(const TraceHeader& h) {
  t_.header = h;
  clear(prev_);
}

void TraceRecorder::begin(const Data& d, const Observation* obs) {
  t_.steps.clear();
  t_.deltas.clear();
  t_.delta_begin.assign(1, 0);
  Data zero;
  clear(zero);
  encode_delta(zero, d, t_.deltas);
  t_.delta_begin.push_back(static_cast<std::uint32_t>(t_.deltas.size()));
  t_.initial_data_hash = hash(d);
  t_.initial_obs_hash = obs != nullptr ? observation_hash(*obs) : 0;
  prev_ = d;
}

void TraceRecorder::add(const Data& d, const Observation* obs, Action a, std::uint8_t flags,
                        std::uint64_t reset_seed) {
  if (t_.steps.size() >= kMaxTraceSteps) arena::throw_capacity("trace steps", kMaxTraceSteps);
  TraceStep s{};
  s.action = a;
  s.flags = flags;
  s.reset_seed = (flags & kStepReset) != 0 ? reset_seed : 0;
  s.data_hash = hash(d);
  s.obs_hash = obs != nullptr ? observation_hash(*obs) : 0;
  t_.steps.push_back(s);
  encode_delta(prev_, d, t_.deltas);
  t_.delta_begin.push_back(static_cast<std::uint32_t>(t_.deltas.size()));
  prev_ = d;
}

std::unique_ptr<TraceSim> make_trace_sim(const TraceHeader& h) {
  auto s = std::make_unique<TraceSim>();
  s->header = h;
  s->model = build_model(h.task, h.cfg);
  if (h.observe) renderer_init(s->renderer, s->model);
  std::memset(static_cast<void*>(&s->obs), 0, sizeof s->obs);
  clear(s->d);
  return s;
}

namespace {
void sim_observe(TraceSim& s) {
  if (!s.header.observe) return;
  ObserveOptions opt;
  opt.patch_size = s.header.patch_size;
  observe(s.model, s.d, s.renderer, s.obs, opt);
}
}  // namespace

void sim_reset(TraceSim& s, std::uint64_t seed) {
  reset(s.model, s.d, seed);
  sim_observe(s);
}

StepResult sim_step(TraceSim& s, Action a) {
  const StepResult r = step(s.model, s.d, a);
  sim_observe(s);
  return r;
}

std::uint64_t sim_obs_hash(const TraceSim& s) {
  return s.header.observe ? observation_hash(s.obs) : 0;
}

Trace record_random(const TraceHeader& h, int steps) {
  if (steps < 0 || static_cast<std::uint32_t>(steps) > kMaxTraceSteps)
    throw std::invalid_argument("steps must be in [0, " + std::to_string(kMaxTraceSteps) + "]");
  auto s = make_trace_sim(h);
  TraceRecorder rec(h);
  rec.trace().header.policy = TracePolicy::Random;
  const Observation* obs = h.observe ? &s->obs : nullptr;
  sim_reset(*s, h.seed);
  rec.begin(s->d, obs);
  RandomPolicy pol = RandomPolicy::from_seed(h.seed);
  for (int k = 0; k < steps; ++k) {
    std::uint8_t flags = 0;
    std::uint64_t seed = 0;
    if (s->d.done) {
      seed = pol.next_episode_seed();
      sim_reset(*s, seed);
      flags = kStepReset;
    }
    const Action a = pol.draw(s->d);
    sim_step(*s, a);
    rec.add(s->d, obs, a, flags, seed);
  }
  return std::move(rec.trace());
}

namespace {
struct ScriptedRecording {
  TraceSim* sim;
  TraceRecorder* rec;
  int max_steps;
};
// The solver's per-step hook: observe as a replay will, then record the step.
void record_solver_step(void* ctx, Data& d, Action a, const StepResult&) {
  auto* r = static_cast<ScriptedRecording*>(ctx);
  (void)d;  // the solver steps r->sim->d itself
  sim_observe(*r->sim);
  if (static_cast<int>(r->rec->trace().steps.size()) < r->max_steps)
    r->rec->add(r->sim->d, r->sim->header.observe ? &r->sim->obs : nullptr, a, 0, 0);
}
}  // namespace

Trace record_scripted(const TraceHeader& h, int max_steps, SolveResult* result) {
  if (max_steps < 1 || static_cast<std::uint32_t>(max_steps) > kMaxTraceSteps)
    throw std::invalid_argument("steps must be in [1, " + std::to_string(kMaxTraceSteps) + "]");
  auto s = make_trace_sim(h);
  TraceRecorder rec(h);
  rec.trace().header.policy = TracePolicy::Scripted;
  sim_reset(*s, h.seed);
  rec.begin(s->d, h.observe ? &s->obs : nullptr);
  ScriptedRecording ctx{s.get(), &rec, max_steps};
  const SolveHook hook{record_solver_step, &ctx};
  const SolveResult r = solve(s->model, s->d, &hook);
  if (result != nullptr) *result = r;
  return std::move(rec.trace());
}

bool apply_delta(const Trace& t, std::size_t k, Data& ref) {
  if (k + 1 >= t.delta_begin.size()) return false;
  const std::uint32_t b = t.delta_begin[k], e = t.delta_begin[k + 1];
  if (b > e || e > t.deltas.size()) return false;
  return apply_runs(t.deltas.data() + b, e - b, ref);
}

// ---- files ----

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
