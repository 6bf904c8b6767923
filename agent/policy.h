// Acting from a trained run checkpoint: the agent of runs/NAME/checkpoint.bin as a policy
// over kitchen observations (`loadkit eval` and `loadkit record --policy CHECKPOINT`).
//
//   std::unique_ptr<agent::CheckpointAgent> p =
//       agent::load_checkpoint_agent("runs/x/checkpoint.bin");   // FormatError: one line
//   int a = agent::act(*p->learner, frame, /*epsilon=*/0.1f, rng);  // agent/learner.h
//   kitchen::Trace t = agent::record_checkpoint(*p, /*seed=*/7, /*steps=*/500, 0.1f);
//
// The agent acts on exactly the observation a trace replay rebuilds (Visibility::Rendered
// and the run's patch size, as in training), so its traces replay with kitchen::replay_trace.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "agent/learner.h"
#include "agent/train.h"
#include "kitchen/model.h"
#include "kitchen/trace.h"

namespace agent {

struct CheckpointAgent {
  TrainConfig cfg;  // the run's configuration (task, agent, preset, patch, seed)
  kitchen::TaskId task{};
  std::unique_ptr<Learner> learner;  // the trained weights (online network acts)
};

// Reads the run header (read_run_header) and the learner section; the rest of the file
// (loop state, replay) is not read. Throws FormatError with one line.
std::unique_ptr<CheckpointAgent> load_checkpoint_agent(const std::string& checkpoint);

// The kitchen configuration the agent was trained in (and its traces are recorded in).
kitchen::TraceHeader checkpoint_trace_header(const CheckpointAgent& p, std::uint64_t seed);

// Runs the agent epsilon-greedily for `steps` steps from reset(seed); a finished episode
// restarts with the next SplitMix64 seed of `seed` (recorded in the trace). The epsilon
// draws come from an Rng of `seed`, so the trace is a function of (checkpoint, seed, steps,
// epsilon). Header: policy Checkpoint, agent slug, preset.
kitchen::Trace record_checkpoint(CheckpointAgent& p, std::uint64_t seed, int steps, float epsilon);

}  // namespace agent
