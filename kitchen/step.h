// The kitchen API: free functions over (const Model&, Data&).
//
//   kitchen::Model m = kitchen::build_model(kitchen::TaskId::CookPotato, {});
//   kitchen::Data d;
//   kitchen::reset(m, d, /*seed=*/7);                      // spawn drawn from d.rng
//   kitchen::StepResult r = kitchen::step(m, d,
//                                         kitchen::make_action(kitchen::ActionType::MoveAhead));
//
// step() never allocates (proven in tests/kitchen/step_test.cc). In Visibility::Geometric
// mode reset/step end by refreshing d.visible with refresh_visible_geometric()
// (kitchen/visibility.h); in Rendered mode the renderer's observe() writes d.visible and
// step/reset leave it alone. The rules step() applies are in kitchen/rules.h, the task
// predicate in kitchen/tasks.h.
#pragma once

#include <cstdint>

#include "kitchen/action.h"
#include "kitchen/data.h"
#include "kitchen/model.h"

namespace kitchen {

// Starts an episode: clears d, seeds d.rng from `seed`, draws the spawn (uniform over the
// 81 positions) from d.rng, places every object at its layout pose.
void reset(const Model& m, Data& d, std::uint64_t seed);
// Same, at a given spawn index 0..80 (the solvers and tests use it); throws std::out_of_range.
void reset_at_spawn(const Model& m, Data& d, std::uint64_t seed, int spawn);

StepResult step(const Model& m, Data& d, Action a);

}  // namespace kitchen
