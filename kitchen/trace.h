// Traces: what a kitchen run did, step by step, in a versioned, checksummed file that
// replays exactly (kitchen/replay.h). Format: docs/formats.md "Trace".
//
//   kitchen::TraceHeader h = kitchen::trace_header(kitchen::TaskId::CookPotato, {}, 7);
//   kitchen::Trace t = kitchen::record_random(h, /*steps=*/200);     // or TraceRecorder
//   kitchen::Trace s = kitchen::record_scripted(h, /*max_steps=*/500);  // the solver's steps
//   kitchen::save_trace(t, "cook.trace");                 // writes cook.trace.tmp, renames
//   kitchen::Trace u;  std::string err;
//   if (!kitchen::load_trace("cook.trace", &u, &err)) ...   // bad bytes: false + one line
//
// Per step the trace keeps the action, the 64-bit hash of the whole kitchen Data (RNG
// included) and of the observation, plus a byte delta of Data against the previous step,
// so the reference state of every step can be rebuilt exactly and compared field by field
// when a replay diverges. Episodes restart inside a trace (flag kStepReset + the seed).
//
// Training runs log their training and evaluation episodes compactly with EpisodeLog
// (seed + actions + final hash, appended to runs/NAME/episodes.bin); `loadkit replay
// runs/NAME --episode K` re-executes one of them.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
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

inline constexpr std::uint32_t kTraceVersion = 1;
// Steps per trace: 100 episodes at the paper's 500-step limit; loading refuses more and
// recording throws past it.
inline constexpr std::uint32_t kMaxTraceSteps = 50000;
// Trace files larger than this are refused before reading: kMaxTraceSteps records with a
// generous 1 KiB of delta each (a random-policy step changes ~100 bytes of Data).
inline constexpr std::uint64_t kMaxTraceFileBytes = 64ull << 20;
// Policy/agent/preset names stored in the header (NUL-padded); longer names are refused.
inline constexpr int kTraceNameBytes = 32;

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
  std::uint64_t seed;            // the first reset's seed (and the random policy's seed)
  char agent[kTraceNameBytes];   // agent slug or checkpoint path tail ("" for random)
  char preset[kTraceNameBytes];  // network preset ("" when none)
  std::uint64_t fingerprint;     // engine::build_fingerprint().hash of the recording binary
  std::uint64_t layout;          // trace_layout_hash() of the recording binary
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

// Files. save_trace writes PATH.tmp then renames; throws std::runtime_error on I/O errors.
void save_trace(const Trace& t, const std::string& path);
// Parses and validates (magic, version, sizes against the caps before any allocation,
// checksum, delta runs, task/config ranges, and that the deltas rebuild states with the
// recorded hashes). On failure returns false and a one-line reason in *err.
bool parse_trace(const std::uint8_t* bytes, std::size_t size, Trace* out, std::string* err);
bool load_trace(const std::string& path, Trace* out, std::string* err);
std::vector<std::uint8_t> serialize_trace(const Trace& t);

// ---- Training-episode log: runs/NAME/episodes.bin (docs/formats.md "Episode log") ----
//
//   kitchen::EpisodeLog log;                              // fixed buffers, no heap per step
//   kitchen::episode_log_open(log, "runs/x/episodes.bin", header);   // creates or appends
//   kitchen::episode_log_begin(log, seed);                // right after reset(m, d, seed)
//   kitchen::episode_log_action(log, a);                  // before each step(m, d, a)
//   kitchen::episode_log_end(log, kitchen::hash(d), kind, step);  // one fwrite + fflush
//
// Each episode is one self-checking record, appended with a single write; a torn record at
// the end (a crash mid-write) is ignored by readers, so the file is always readable. Records
// are training or evaluation episodes (EpisodeKind): an evaluation runs while a training
// episode is open, so each kind has its own open episode, and records are indexed 0, 1, 2,
// ... in the order they end, whatever their kind.

// 2: records carry their kind and training step (version 1 had training episodes only).
inline constexpr std::uint32_t kEpisodeLogVersion = 2;
// Actions per logged episode: the paper's 500-step limit with 2x headroom; past it
// episode_log_action throws arena::CapacityError.
inline constexpr int kMaxEpisodeActions = 1000;

enum class EpisodeKind : std::uint8_t { Training = 0, Evaluation = 1 };
inline constexpr int kNumEpisodeKinds = 2;
const char* episode_kind_name(EpisodeKind k);

// The episode being logged (one per kind). Plain data: agent/train.cc keeps the open
// training episode in its checkpoint, so a resumed run logs it whole.
struct OpenEpisode {
  std::uint64_t seed = 0;
  int num_actions = 0;
  bool open = false;
  Action actions[kMaxEpisodeActions];
};

struct EpisodeLog {
  std::FILE* file = nullptr;
  TraceHeader header{};
  std::uint32_t next_index = 0;  // index of the next record
  OpenEpisode episode[kNumEpisodeKinds];
  std::uint8_t record[64 + 2 * kMaxEpisodeActions];  // one encoded record
};

// Opens (creating with the header written via PATH.tmp + rename) or appends to a log. An
// existing log with another task/config/layout/version is refused (throws
// std::runtime_error). A torn tail is dropped, and so is every record past the first
// `keep` (a resumed training run keeps the records written before its checkpoint; a fresh
// run passes 0).
inline constexpr std::uint32_t kKeepAllEpisodes = 0xFFFFFFFFu;
void episode_log_open(EpisodeLog& log, const std::string& path, const TraceHeader& h,
                      std::uint32_t keep = kKeepAllEpisodes);
void episode_log_begin(EpisodeLog& log, std::uint64_t seed,
                       EpisodeKind kind = EpisodeKind::Training);
void episode_log_action(EpisodeLog& log, Action a, EpisodeKind kind = EpisodeKind::Training);
// Appends the open episode of `kind` as the next record; `step`: the training env step at
// which it ended (training) or at which the evaluation ran (evaluation).
void episode_log_end(EpisodeLog& log, std::uint64_t final_data_hash,
                     EpisodeKind kind = EpisodeKind::Training, std::uint64_t step = 0);
void episode_log_close(EpisodeLog& log);

struct LoggedEpisode {
  std::uint32_t index;
  EpisodeKind kind;
  std::uint64_t step;
  std::uint64_t seed;
  std::uint64_t final_hash;
  std::vector<Action> actions;
};
// Reads episode `index` (and the header). False + one line when missing or malformed.
bool read_logged_episode(const std::string& path, std::uint32_t index, TraceHeader* h,
                         LoggedEpisode* out, std::string* err);
// The number of complete records (a torn tail not counted). False + one line when the file
// is not a readable episode log.
bool count_logged_episodes(const std::string& path, std::uint32_t* count, std::string* err);
// Reads the header and hands records 0 .. count-1 to f in order, in one pass (a training
// run's replay is rebuilt from them). False + one line when the file is malformed or holds
// fewer than `count` complete records.
bool for_each_logged_episode(const std::string& path, std::uint32_t count, TraceHeader* h,
                             const std::function<void(const LoggedEpisode&)>& f, std::string* err);

}  // namespace kitchen
