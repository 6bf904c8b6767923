// What the agent sees without rendering: its camera, geometric visibility and the oracle
// features (docs/kitchen.md "Visibility", "Oracle features").
//
//   kitchen::Camera c = kitchen::camera(m, d);            // for the renderer
//   kitchen::refresh_visible_geometric(m, d);             // d.visible, as reset/step do
//   float f[kitchen::kOracleFeatures];
//   kitchen::oracle_features(m, d, d.visible[0], f);      // f[kitchen::oracle::kCooked] ...
//
// Defined in kitchen/visibility.cc; nothing here allocates.
#pragma once

#include "engine/math.h"
#include "kitchen/data.h"
#include "kitchen/model.h"
#include "kitchen/observation_contract.h"

namespace kitchen {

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

// Writes the kOracleFeatures ground-truth features of object `id` in the order of
// kitchen::oracle::Feature (kitchen/observation_contract.h; docs/kitchen.md "Oracle
// features"). Flags are 0/1; temperature is -1 Cold, 0 RoomTemp, +1 Hot.
void oracle_features(const Model& m, const Data& d, int id, float* out);

// Geometric visibility (docs/kitchen.md "Visibility"): interactable, active, not held or
// carried, not inside a closed container, bounds projected into the 300x300 frame covering
// more than 50 px (clipped rectangle area), and the segment from the eye to the bounds
// centre or top-face centre not blocked by static furniture. Ordered by projected area
// descending, then id ascending; at most kMaxVisible.
void refresh_visible_geometric(const Model& m, Data& d);

// Distance from the eye to the nearest point of id's bounds (the 1.5 m rule uses it).
float eye_distance(const Model& m, const Data& d, int id);

}  // namespace kitchen
