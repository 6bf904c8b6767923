// Trace recording, deltas and the re-executable run of a header (files: trace_file.cc).
#include "kitchen/trace.h"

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

// Runs closer than this are merged: a run header costs 8 bytes.
constexpr std::size_t kMergeGap = 8;

// the one binary I/O layer: little-endian byte writer, bounds-checked reader
using Writer = engine::ByteWriter;
using Reader = engine::ByteReader;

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

}  // namespace kitchen
