// The kitchen as the Python package sees it: one task kitchen with its renderer and
// observation, stepped by flat action index, written into caller-owned output buffers.
//
//   python::EnvCore e;
//   python::core_init(e, {kitchen::TaskId::FillCup, /*patch=*/32, /*max_steps=*/500});
//   python::core_reset(e, 7);                 // kitchen seed 7; the seed chain restarts at 7
//   python::core_reset_next(e);               // the chain's next seed (an unseeded reset)
//   kitchen::StepResult r = python::core_step(e, /*action=*/0);   // MoveAhead, no heap
//   python::write_obs(e, out);                // copies into the arrays out points at
//   std::vector<std::uint8_t> s = python::get_state(e);  // exact snapshot (build + task)
//   python::set_state(e, s.data(), s.size());            // StateError on foreign bytes
//
// Actions are the networks' indices (agent/learner.h): 0..7 navigation, then 8 + 8 k + j
// is interaction j on visible object k. The kitchen lists objects by a rendered visibility
// mode (by default the pixel bounding box in the latest layout, a training run's defaults),
// so a policy in the kitchen it was trained in (its checkpoint's visibility and layout) sees
// exactly what it was trained on, and `loadkit record --policy` traces replay against this
// env step for step.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "kitchen/action.h"
#include "kitchen/data.h"
#include "kitchen/model.h"
#include "kitchen/observation.h"
#include "kitchen/render.h"

namespace python {

// 8 navigation actions + 8 interactions on each of the kMaxVisible object slots.
inline constexpr int kNumActions =
    kitchen::kNumNavActions + kitchen::kNumInteractions * kitchen::kMaxVisible;
inline constexpr int kBoxFields = 4;  // x0, y0, x1, y1 in the 300x300 frame

// Refused snapshot bytes (another build, task, configuration, or damaged bytes).
class StateError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct EnvConfig {
  kitchen::TaskId task = kitchen::TaskId::SliceBread;
  int patch = kitchen::kPatchSmall;  // kPatchSmall or kPatchLarge
  int max_steps = 500;               // truncation limit (the paper's 500)
  kitchen::Visibility visibility = kitchen::Visibility::RenderedBox;  // a rendered mode
  int layout = kitchen::kLatestLayout;
};

// The kitchen of an env: cfg's visibility, layout and step limit (also what the traces it
// records say).
kitchen::KitchenConfig kitchen_config(const EnvConfig& cfg);

struct EnvCore {
  EnvConfig cfg;
  // Shared by the envs of a vector (the model is immutable; a renderer keeps no state
  // between frames, so the envs stepped on one thread share one and keep it in cache).
  std::shared_ptr<const kitchen::Model> model;
  std::unique_ptr<kitchen::Data> data;
  std::shared_ptr<kitchen::Renderer> renderer;
  std::unique_ptr<kitchen::Observation> obs;
  kitchen::ObserveOptions opt;
  std::uint64_t seed_chain = 0;  // SplitMix64 state: seeds of unseeded resets
  bool started = false;          // a reset has happened
  bool over = false;             // the episode ended (success or truncation)
};

// std::invalid_argument for a bad patch size, step limit, visibility (not a rendered mode)
// or layout: what core_init and a recorded trace's header accept.
void check_env_config(const EnvConfig& cfg);

// Builds the model and renderer (the only allocations), or takes the given ones (a model
// built for cfg, a renderer initialized for that model). Checks cfg (check_env_config).
void core_init(EnvCore& e, const EnvConfig& cfg,
               std::shared_ptr<const kitchen::Model> model = nullptr,
               std::shared_ptr<kitchen::Renderer> renderer = nullptr);
// reset(m, d, seed) + observe; the episode-seed chain restarts at `seed`.
void core_reset(EnvCore& e, std::uint64_t seed);
// reset + observe with the chain's next seed (SplitMix64 over the chain, as `loadkit
// record` restarts finished episodes); the chain goes on. std::logic_error before a reset.
void core_reset_next(EnvCore& e);
// step + observe. std::out_of_range for an action outside [0, kNumActions),
// std::logic_error before the first reset or after the episode ended. Never allocates.
kitchen::StepResult core_step(EnvCore& e, int action);
// Decodes a flat index into the kitchen's action (no range check).
kitchen::Action decode(int action);

// Where write_obs copies the current observation; null members are skipped. Sizes:
// ego 84*84, patches 20*P*P, mask 20, boxes 20*4, loc 6, oracle 20*14, action_mask
// kNumActions. Slots past the visible objects are written as zeros.
struct ObsOut {
  std::uint8_t* ego = nullptr;
  std::uint8_t* patches = nullptr;
  std::int8_t* mask = nullptr;
  std::int16_t* boxes = nullptr;
  float* loc = nullptr;
  float* oracle = nullptr;
  std::int8_t* action_mask = nullptr;
};
void write_obs(const EnvCore& e, const ObsOut& out);
// The 300x300 RGB frame of the current state (3 * 300 * 300 bytes, row-major HWC).
void render_rgb(EnvCore& e, std::uint8_t* rgb);
// kitchen::hash of the current Data.
std::uint64_t state_hash(const EnvCore& e);

// Snapshot: a header (magic, version, build fingerprint, Data layout, task, config) then
// the whole Data and the env's seed chain and flags, with a checksum over all of it.
std::vector<std::uint8_t> get_state(const EnvCore& e);
// Restores a snapshot and re-renders its observation; StateError with one line otherwise.
void set_state(EnvCore& e, const std::uint8_t* bytes, std::size_t size);

}  // namespace python
