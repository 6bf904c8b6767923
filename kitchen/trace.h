// Traces: what a kitchen run did, step by step, in a versioned, checksummed file that
// replays exactly (kitchen/replay.h). Format: docs/formats.md "Trace".
//
//   kitchen::TraceHeader h = kitchen::trace_header(kitchen::TaskId::CookPotato, {}, 7);
//   kitchen::Trace t = kitchen::record_random(h, /*steps=*/200);     // or TraceRecorder
//   kitchen::Trace s = kitchen::record_scripted(h, /*max_steps=*/500);  // the solver's steps
//   kitchen::save_trace(t, "cook.trace");                 // kitchen/trace_file.h: the files
//
// Per step the trace keeps the action, the 64-bit hash of the whole kitchen Data (RNG
// included) and of the observation, plus a byte delta of Data against the previous step,
// so the reference state of every step can be rebuilt exactly and compared field by field
// when a replay diverges. Episodes restart inside a trace (flag kStepReset + the seed).
//
// Training runs log their episodes compactly in agent/episode_log.h (seed + actions + final
// hash, whose header embeds this file's TraceHeader); `loadkit replay runs/NAME --episode K`
// re-executes one of them with kitchen::replay_actions (kitchen/replay.h).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "kitchen/action.h"
#include "kitchen/data.h"
#include "kitchen/model.h"
#include "kitchen/observation.h"
#include "kitchen/render.h"
#include "kitchen/solver.h"

namespace kitchen {

// The trace format's version (kitchen/trace_file.h); part of trace_layout_hash.
inline constexpr std::uint32_t kTraceVersion = 1;
// Steps per trace: 100 episodes at the paper's 500-step limit; loading refuses more and
// recording throws past it.
inline constexpr std::uint32_t kMaxTraceSteps = 50000;
// What recorded the trace, as free text in the header (NUL-padded; an agent trace says
// "AGENT PRESET"): 64 bytes, the space two 32-byte names took in files before it.
inline constexpr int kTraceProducerBytes = 64;

// What chose the actions.
enum class TracePolicy : std::uint8_t { Random = 0, Scripted = 1, Checkpoint = 2, Agent = 3 };
const char* trace_policy_name(TracePolicy p);

struct TraceHeader {
  TaskId task;
  KitchenConfig cfg;
  std::int32_t patch_size;  // observation patch size (kPatchSmall / kPatchLarge)
  std::uint8_t observe;     // 1: every step rendered and obs hashes kept (required in
                            //    Visibility::Rendered, where observe() writes d.visible)
  TracePolicy policy;
  std::uint64_t seed;                  // the first reset's seed (and the random policy's seed)
  char producer[kTraceProducerBytes];  // what chose the actions beyond `policy` ("" when
                                       // nothing more is known), NUL-terminated
  std::uint64_t fingerprint;           // engine::build_fingerprint().hash of the recording binary
  std::uint64_t layout;                // trace_layout_hash() of the recording binary
};

// Step flags.
inline constexpr std::uint8_t kStepReset = 1;  // reset(m, d, reset_seed) before the action

struct TraceStep {
  Action action;
  std::uint8_t flags;
  std::uint64_t reset_seed;  // valid with kStepReset
  std::uint64_t data_hash;   // kitchen::hash(d) after the step (and after observe)
  std::uint64_t obs_hash;    // observation_hash(obs) after the step (0 when !observe)
};

struct Trace {
  TraceHeader header;
  std::uint64_t initial_data_hash = 0;  // after reset(seed) (+ observe)
  std::uint64_t initial_obs_hash = 0;
  std::vector<TraceStep> steps;
  // Data delta of step k (0 = the initial state against an all-zero Data, k >= 1 = step k
  // against step k-1): bytes [delta_begin[k], delta_begin[k+1]) of `deltas`, encoded as
  // runs (u32 offset, u32 length, bytes).
  std::vector<std::uint8_t> deltas;
  std::vector<std::uint32_t> delta_begin;  // steps.size() + 2 entries
};

// A header with the current build's fingerprint and layout, random policy, observe on.
TraceHeader trace_header(TaskId task, const KitchenConfig& cfg, std::uint64_t seed);
// Layout of everything a trace's deltas and hashes depend on (Data, Observation, fields).
std::uint64_t trace_layout_hash();
// Hash of every field of an observation (used parts and the zeroed rest alike).
std::uint64_t observation_hash(const Observation& obs);

// Builds a trace step by step (not a hot path: it appends to vectors).
//   TraceRecorder rec(h);  rec.begin(m, d, obs_or_null);   // after reset (+ observe)
//   rec.add(m, d, obs_or_null, action, flags, reset_seed); // after each step (+ observe)
class TraceRecorder {
 public:
  explicit TraceRecorder(const TraceHeader& h);
  void begin(const Data& d, const Observation* obs);
  void add(const Data& d, const Observation* obs, Action a, std::uint8_t flags,
           std::uint64_t reset_seed);
  Trace& trace() { return t_; }

 private:
  Trace t_;
  Data prev_;
};

// One re-executable run of a trace header: the model, the state, the renderer and the
// observation (heap-allocated once; the steps themselves do not allocate).
struct TraceSim {
  TraceHeader header;
  Model model;
  Data d;
  Renderer renderer;
  Observation obs;
};
// Builds the model for h.task/h.cfg and, when h.observe, the renderer.
std::unique_ptr<TraceSim> make_trace_sim(const TraceHeader& h);
// reset(m, d, seed), then observe when h.observe.
void sim_reset(TraceSim& s, std::uint64_t seed);
// step(m, d, a), then observe when h.observe.
StepResult sim_step(TraceSim& s, Action a);
// observation_hash(s.obs) when h.observe, else 0.
std::uint64_t sim_obs_hash(const TraceSim& s);

// Runs the random policy (kitchen/scenarios.h, seeded with h.seed) for `steps` steps from
// reset(h.seed), resetting with the policy's next episode seed whenever an episode ends.
Trace record_random(const TraceHeader& h, int steps);

// Runs the scripted solver (kitchen/solver.h) for one episode from reset(h.seed), recording
// every step it takes through its SolveHook; the trace keeps the first max_steps of them
// (the solver's episode ends at cfg.max_steps anyway). *result: the solver's verdict.
Trace record_scripted(const TraceHeader& h, int max_steps, SolveResult* result = nullptr);

// Applies delta k of t to `ref` (the previous reference state). Returns false when the
// delta is malformed (load_trace has already validated loaded traces).
bool apply_delta(const Trace& t, std::size_t k, Data& ref);

// Files: save_trace / load_trace and the header's byte codec (kitchen/trace_file.h).

}  // namespace kitchen
