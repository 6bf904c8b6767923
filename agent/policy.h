// Acting from a trained run checkpoint: the agent of runs/NAME/checkpoint.bin as a policy
// over kitchen observations (`loadkit eval` and `loadkit record --policy CHECKPOINT`).
//
//   std::unique_ptr<agent::CheckpointAgent> p =
//       agent::load_checkpoint_agent("runs/x/checkpoint.bin");   // FormatError: one line
//   int a = agent::act(*p->learner, frame, /*epsilon=*/0.1f, rng);  // agent/learner.h
//   kitchen::Trace t = agent::record_checkpoint(*p, /*seed=*/7, /*steps=*/500, 0.1f);
//   std::vector<agent::ExplainedStep> e = agent::explain_episode(*p, 7, 500, 0.0f);
//
// The agent acts on exactly the observation a trace replay rebuilds (Visibility::Rendered
// and the run's patch size, as in training), so its traces replay with kitchen::replay_trace.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "agent/learner.h"
#include "agent/train_config.h"
#include "kitchen/catalog.h"
#include "kitchen/model.h"
#include "kitchen/trace.h"

namespace agent {

struct CheckpointAgent {
  TrainConfig cfg;  // the run's configuration (task, agent, preset, patch, seed)
  kitchen::TaskId task{};
  std::unique_ptr<Learner> learner;      // the trained weights (online network acts)
  std::uint64_t first_success_step = 0;  // the run's first training success (0: none yet)
};

// Reads the run header (read_run_header) and the learner section; the rest of the file
// (loop state, experience memory) is not read. Throws FormatError with one line.
std::unique_ptr<CheckpointAgent> load_checkpoint_agent(const std::string& checkpoint);

// The kitchen configuration the agent was trained in (and its traces are recorded in).
kitchen::TraceHeader checkpoint_trace_header(const CheckpointAgent& p, std::uint64_t seed);

// Runs the agent epsilon-greedily for `steps` steps from reset(seed); a finished episode
// restarts with the next SplitMix64 seed of `seed` (recorded in the trace). The epsilon
// draws come from an Rng of `seed`, so the trace is a function of (checkpoint, seed, steps,
// epsilon). Header: policy Checkpoint, agent slug, preset.
kitchen::Trace record_checkpoint(CheckpointAgent& p, std::uint64_t seed, int steps, float epsilon);

// One step of an explained episode: what the agent did and the values it chose between
// (`loadkit explain`: why a greedy policy stalls, e.g. repeating an action that fails).
struct ExplainedStep {
  kitchen::Action action{};           // the action taken
  int target_id = -1;                 // model object id of an interaction's target; -1: navigation
  kitchen::ObjectType target_type{};  // its type (when target_id >= 0)
  int visible = 0;                    // objects present in the frame acted on
  bool greedy = true;                 // false: an epsilon draw
  bool ok = false;                    // the action changed the world (StepResult::action_ok)
  kitchen::Failure failure{};         // why not
  float reward = 0.0f;
  float q_action = 0.0f;      // Q of the action taken
  int best_nav = 0;           // the best navigation action (ActionType) ...
  float q_best_nav = 0.0f;    // ... and its Q
  int best_interaction = -1;  // the best interaction's action index (-1: no object) ...
  float q_best_interaction = 0.0f;
  bool success = false;  // the task was completed on this step
};

// Optional per-step hooks of explain_episode (`loadkit view` draws each step with them):
// chose() right after the agent chose (env holds the frame acted on, the online network's
// tape that frame's forward pass, q its Q values; e's outcome fields are not set yet),
// stepped() right after env_step (e complete).
struct Env;
struct ExplainHook {
  void (*chose)(void* ctx, const Env& env, const ExplainedStep& e, const float* q) = nullptr;
  void (*stepped)(void* ctx, const Env& env, const ExplainedStep& e) = nullptr;
  void* ctx = nullptr;
};

// Plays one episode from reset(seed) (the training kitchen, as evaluation does) for at most
// `max_steps` steps, epsilon-greedily with the epsilon draws of an Rng of `seed`, and
// returns every step with the online network's Q values. A function of (checkpoint, seed,
// max_steps, epsilon).
std::vector<ExplainedStep> explain_episode(CheckpointAgent& p, std::uint64_t seed, int max_steps,
                                           float epsilon, const ExplainHook* hook = nullptr);

}  // namespace agent
