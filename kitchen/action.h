// Actions the agent takes and what a step reports back.
//
//   kitchen::Action a{static_cast<uint8_t>(kitchen::ActionType::Pickup), 3};  // 4th visible
//   kitchen::StepResult r = kitchen::step(m, d, a);
//   if (!r.action_ok) std::puts(kitchen::failure_name(r.failure));
//
// The order of ActionType is the networks' output order: 8 navigation actions, then 8
// interactions. `target` indexes the current visible-object list d.visible (ignored for
// navigation). Out-of-range types or targets are failed actions, never crashes.
#pragma once

#include <cstdint>

namespace kitchen {

enum class ActionType : std::uint8_t {
  // navigation
  MoveAhead = 0,
  MoveBack = 1,
  MoveRight = 2,
  MoveLeft = 3,
  LookUp = 4,
  LookDown = 5,
  RotateRight = 6,
  RotateLeft = 7,
  // interactions on d.visible[target]
  Pickup = 8,
  Put = 9,
  Open = 10,
  Close = 11,
  ToggleOn = 12,
  ToggleOff = 13,
  Slice = 14,
  Fill = 15,
};
inline constexpr int kNumActionTypes = 16;
inline constexpr int kNumNavActions = 8;
inline constexpr int kNumInteractions = 8;

struct Action {
  std::uint8_t type;    // an ActionType value; >= kNumActionTypes fails with BadActionType
  std::uint8_t target;  // index into d.visible for interactions
};
inline Action make_action(ActionType t, int target = 0) {
  return {static_cast<std::uint8_t>(t), static_cast<std::uint8_t>(target)};
}
inline bool is_navigation(std::uint8_t type) {
  return type < kNumNavActions;
}

// Why an action did nothing. One X-macro list for the enum and the names.
// clang-format off
#define LK_FAILURES(X)                                                                \
  X(None) X(EpisodeOver) X(BadActionType) X(BadTarget) X(Blocked) X(PitchLimit)       \
  X(TooFar) X(HandFull) X(HandEmpty) X(NotPickupable) X(InsideClosed)                 \
  X(NotReceptacle) X(ReceptacleClosed) X(PutIntoSelf) X(NoRoom) X(NotOpenable)        \
  X(AlreadyOpen) X(AlreadyClosed) X(NotToggleable) X(AlreadyOn) X(AlreadyOff)         \
  X(MustBeClosed) X(NeedsKnife) X(NotSliceable) X(AlreadySliced) X(NotFillable)       \
  X(AlreadyFilled) X(NotInSink)
// clang-format on
enum class Failure : std::uint8_t {
#define LK_X(name) name,
  LK_FAILURES(LK_X)
#undef LK_X
};
const char* failure_name(Failure f);
// "MoveAhead" ... "Fill" (the ActionType enumerator names); "?" past kNumActionTypes.
const char* action_type_name(std::uint8_t type);

struct StepResult {
  float reward;     // -0.04 every step, +1 more on the step the task is completed
  bool done;        // success (cfg.end_on_success) or truncation: the episode is over
  bool truncated;   // the step limit ended the episode (before, or without end_on_success
                    // also after, a success)
  bool success;     // the task predicate holds for the first time this episode (terminal
                    // unless cfg.end_on_success is false; d.success keeps it)
  bool action_ok;   // the action changed the world as asked
  Failure failure;  // why not, when !action_ok
};

}  // namespace kitchen
