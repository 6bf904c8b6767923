// The configuration of one training run: what `loadkit train` is asked to do, checked,
// and recorded once in the run checkpoint's header and in config.txt.
//
//   agent::TrainConfig c;  c.task = "toast-bread";  c.agent = "load";
//   agent::apply_protocol(c, "results");      // agent/protocol.h: a named learning protocol
//   agent::validate(c);                       // std::invalid_argument, one line
//   std::string text = agent::config_text(c); // config.txt: one "key value" line per field
//
// LK_TRAIN_CONFIG lists the recorded fields once, in file order; it drives the
// checkpoint header's write and read (agent/run_checkpoint.h), config.txt and the test
// that compares them, so a field added here reaches all of them.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "agent/epsilon.h"
#include "kitchen/model.h"
#include "nets/models.h"

namespace agent {

struct TrainConfig {
  std::string task = "fill-cup";
  std::string agent = "load";
  std::string preset = "compact";
  std::string protocol = "paper";  // the named protocol the settings start from
  std::uint64_t seed = 1;
  std::uint64_t steps = 500000;      // the paper's sample budget
  std::uint64_t eval_every = 25000;  // paper: evaluate every 25K frames ...
  std::uint64_t eval_frames = 5000;  // ... for 5K frames
  float eval_epsilon = 0.1f;         // paper appendix table
  std::uint64_t learn_start = 1000;  // env steps before the first update (paper silent)
  int update_every = 0;              // env steps per gradient step; 0: the preset's
                                     // default_update_every (docs/agent.md)
  EpsilonSchedule epsilon;           // 1 -> 0.1 (docs/agent.md)
  // the schedule's clock starts at the end of the first successful training episode, and
  // epsilon stays at its start until then (docs/agent.md "Learning"; off: the paper's)
  bool epsilon_from_first_success = false;
  float lr = 1.8e-5f;                  // Adam learning rate (paper appendix table)
  float target_tau = 0.00067f;         // Polyak target smoothing per gradient step (paper)
  float q_init = 0.0f;                 // added to the Q heads' output biases at init
  float model_temperature = 8.75e-5f;  // LOAD head's tau (paper's hyperparameter table)
  bool sil_return_bound = false;       // SIL targets bounded below by the return
                                       // (agent::LearnerConfig; off: the paper's text)
  // every TD target clamped to the returns the kitchen's rewards allow (docs/agent.md
  // "Learning"; off: the paper's)
  bool td_target_bound = false;
  std::uint32_t replay_frames = 150000;  // paper: regular replay buffer
  std::uint32_t sil_frames = 50000;      // paper: SIL buffer
  int patch = 32;                        // object patch side (32; 64 for slice/salad)
  // how objects are listed: "pixel-box" (a pixel bounding box of more than 50 px, the
  // paper's environment table; kitchen/model.h) or "rendered" (more than 50 rendered pixels,
  // what runs before the setting existed used)
  std::string visibility = "pixel-box";
  int layout = kitchen::kLatestLayout;  // the kitchen's homes (kitchen/model.h "Layouts")
  std::string out;                      // run directory ("" = no files: tests)
  bool progress = true;                 // progress bar / periodic lines on stderr
  int threads = 1;  // learner threads (not recorded: the results are the same for any count)
  // test hook: called after every env step with the step count (e.g. to SIGKILL)
  std::function<void(std::uint64_t)> on_step;
};

// The fields a run records, in the order of the checkpoint header and config.txt:
// X(name, since) with `since` the run-checkpoint version that added the field (a header
// of an older version does not hold it, and reads it as TrainConfig's default - or, for
// the protocol, as agent::protocol_of).
// clang-format off
#define LK_TRAIN_CONFIG(X)          \
  X(task, 1)                        \
  X(agent, 1)                       \
  X(preset, 1)                      \
  X(protocol, 9)                    \
  X(seed, 1)                        \
  X(steps, 1)                       \
  X(eval_every, 1)                  \
  X(eval_frames, 1)                 \
  X(eval_epsilon, 1)                \
  X(learn_start, 1)                 \
  X(update_every, 1)                \
  X(epsilon, 1)                     \
  X(epsilon_from_first_success, 12) \
  X(lr, 4)                          \
  X(target_tau, 4)                  \
  X(q_init, 5)                      \
  X(model_temperature, 6)           \
  X(sil_return_bound, 7)            \
  X(td_target_bound, 13)            \
  X(replay_frames, 1)               \
  X(sil_frames, 1)                  \
  X(patch, 1)                       \
  X(visibility, 10)                 \
  X(layout, 11)
// clang-format on

// Env steps per gradient step when TrainConfig::update_every is 0: 8 for `compact` (so a
// 500,000-frame run fits the one-hour budget on one core, docs/agent.md), 4 (Atari
// DQN's ratio) for `paper` and `tiny`.
int default_update_every(const std::string& preset);

// `c` with its observation fields (ego side, location floats, object slots, oracle features
// and category slots) set from the kitchen's observation contract.
nets::ModelConfig with_observation_contract(nets::ModelConfig c);
// Networks of a preset name: "paper" and "compact" (nets), and "tiny" (tests and smoke
// runs only: the same code at a fraction of the cost; never reported as a result), with
// the observation contract's shapes.
nets::ModelConfig net_config(const std::string& preset);

// Throws std::invalid_argument (one line) for unknown task / agent / preset / protocol or
// bad numbers.
void validate(const TrainConfig& c);

// The kitchen's visibility mode of c.visibility (std::invalid_argument when it is neither
// "rendered" nor "pixel-box"): the training, evaluation and policy kitchens all use it.
kitchen::Visibility visibility_of(const TrainConfig& c);
// The kitchen a run trains and evaluates in: c's visibility and layout, the paper's episode
// settings.
kitchen::KitchenConfig kitchen_config_of(const TrainConfig& c);

// config.txt: "name value" per LK_TRAIN_CONFIG field, in its order.
std::string config_text(const TrainConfig& c);

}  // namespace agent
