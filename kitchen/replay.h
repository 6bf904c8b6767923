// Exact replay of traces: re-execute, check every step's hashes, name the first divergence.
//
//   kitchen::Trace t;  std::string err;
//   kitchen::load_trace("cook.trace", &t, &err);
//   kitchen::ReplayResult r = kitchen::replay_trace(t, {});
//   if (r.diverged) std::fputs(r.report.c_str(), stderr);    // step, hashes, field values
//   kitchen::TraceDiff d = kitchen::diff_traces(a, b);         // first step a and b differ
//
// The trace carries the reference state of every step (as Data deltas), so a divergence is
// reported Jolt-DeterminismLog style: every differing element of Data (from the declared
// field list, kitchen/data.h) with the expected and the replayed value, floats as hex
// floats (%a), which print every bit.
#pragma once

#include <cstdint>
#include <string>

#include "kitchen/data.h"
#include "kitchen/trace.h"

namespace kitchen {

struct ReplayOptions {
  int until = -1;  // replay steps 1..until (-1: all)
  // Called after each step's step()+observe(), before hashing (step 0 = after the reset).
  // Tests use it to perturb the state; the CLI to write frames.
  void (*after_step)(void* ctx, int step, TraceSim& sim) = nullptr;
  void* ctx = nullptr;
};

struct ReplayResult {
  int steps = 0;          // steps replayed (up to and including a divergent one)
  bool diverged = false;  // stops at the first divergence
  int step = -1;          // the divergent step (0 = the initial state)
  bool data_differs = false, obs_differs = false;
  int num_fields = 0;       // differing Data elements at that step
  std::string first_field;  // e.g. "pose[31]" ("" when only the observation differs)
  std::string report;       // multi-line human report
};

ReplayResult replay_trace(const Trace& t, const ReplayOptions& opt);

// Lines "  field[i]: expected V  got W" for every differing element, at most max_lines
// (then "  ... N more"). Floats print as hex floats.
std::string field_report(const Data& expected, const Data& got, int max_lines);
// One element's value as text (hex floats for float members).
std::string field_value(const Data& d, const char* field, int index);

struct TraceDiff {
  bool header_differs = false;  // task, config, seed or policy differ
  std::string header_report;
  bool differs = false;     // some step differs
  int step = -1;            // first differing step (0 = initial state)
  std::string first_field;  // its first differing Data element, e.g. "pose[31]" ("" if none)
  std::string report;
};
// Compares two traces step by step (actions, hashes) and reports the first differing step
// with the Data fields that differ there (rebuilt from both traces' deltas).
TraceDiff diff_traces(const Trace& a, const Trace& b);

// Replays one logged episode (agent/episode_log.h): reset(seed), its actions, then compares
// the final Data hash. after_step and until as in ReplayOptions.
struct EpisodeReplay {
  int steps = 0;
  bool match = false;
  std::uint64_t final_hash = 0;
  bool success = false;
};
EpisodeReplay replay_actions(const TraceHeader& h, std::uint64_t seed, const Action* actions,
                             std::size_t count, std::uint64_t final_hash, const ReplayOptions& opt);

}  // namespace kitchen
