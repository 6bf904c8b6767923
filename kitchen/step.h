// The kitchen API: free functions over (const Model&, Data&).
//
//   kitchen::Model m = kitchen::build_model(kitchen::TaskId::CookPotato, {});
//   kitchen::Data d;
//   kitchen::reset(m, d, /*seed=*/7);                      // spawn drawn from d.rng
//   kitchen::StepResult r = kitchen::step(m, d,
//   kitchen::make_action(kitchen::ActionType::MoveAhead)); float f[kitchen::kOracleFeatures];
//   kitchen::oracle_features(m, d, d.visible[0], f);
//   kitchen::Camera c = kitchen::camera(m, d);            // for the renderer
//
// step() never allocates (proven in tests/kitchen/step_test.cc). In Visibility::Geometric
// mode reset/step end by refreshing d.visible with refresh_visible_geometric(); in Rendered
// mode the renderer's observe() writes d.visible and step/reset leave it alone.
#pragma once

#include <cstdint>

#include "engine/math.h"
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

// The camera of the agent. Image convention for a kImageSize^2 frame with FOV 90°:
// focal = kImageSize / 2 px; a camera-frame point (x right, y up, z forward) projects to
// u = S/2 + f x / z, v = S/2 - f y / z (v grows downwards).
struct Camera {
  engine::Vec3 eye;      // world position
  float yaw;             // radians, 0 = North (+z), +pi/2 = East (+x)
  float pitch;           // radians, positive = looking down
  engine::Vec3 forward;  // unit view direction
  engine::Vec3 right;    // unit, image +u
  engine::Vec3 up;       // unit, image -v
  float fov_y;           // radians (pi/2)
};
Camera camera(const Model& m, const Data& d);
// Where a held object's origin rides: kHandAhead in front of the body axis (just past the
// body radius, so it stays inside the room at the walls), kHandBelowEye below the eye.
inline constexpr float kHandAhead = 0.3f;
inline constexpr float kHandBelowEye = 0.4f;
engine::Vec3 hand_position(const Model& m, const Data& d);

// Writes the 14 ground-truth features of object `id` (docs/kitchen.md "Oracle features"):
//   0 category (ObjectType value), 1 insideOf (1 if resting on/in a receptacle),
//   2 contains (1 if some object rests on/in it), 3 distance (m, eye to nearest point of the
//   bounds), 4 visible (1 if in d.visible), 5 toggled, 6 broken, 7 filledWithLiquid,
//   8 dirty, 9 cooked, 10 sliced, 11 open, 12 pickedUp, 13 temperature (-1 Cold, 0 RoomTemp,
//   +1 Hot). Flags are 0/1.
void oracle_features(const Model& m, const Data& d, int id, float* out);

// Geometric visibility (docs/kitchen.md "Visibility"): interactable, active, not held or
// carried, not inside a closed container, bounds projected into the 300x300 frame covering
// more than 50 px (clipped rectangle area), and the segment from the eye to the bounds
// centre or top-face centre not blocked by static furniture. Ordered by projected area
// descending, then id ascending; at most kMaxVisible.
void refresh_visible_geometric(const Model& m, Data& d);

// The current collision shape of object id (a sliced object keeps only its end piece).
const engine::Compound& object_shape(const Model& m, const Data& d, int id);
// True when id is inside a closed openable receptacle (at any depth).
bool inside_closed(const Model& m, const Data& d, int id);
// True when `anc` is id's parent, grandparent, ...
bool is_ancestor(const Data& d, int anc, int id);
// True when id is carried: some ancestor of it is held.
bool held_ancestor(const Data& d, int id);
// Distance from the eye to the nearest point of id's bounds (the 1.5 m rule uses it).
float eye_distance(const Model& m, const Data& d, int id);
// Recomputes d.aabb[id] from the current pose and shape.
void refresh_bounds(const Model& m, Data& d, int id);
// Task predicate on the current state.
bool task_success(const Model& m, const Data& d);
// Recomputes d.parent for every object from geometry (docs/kitchen.md "Containment").
void update_containment(const Model& m, Data& d);

}  // namespace kitchen
