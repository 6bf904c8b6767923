// A deterministic drop-to-rest solver on FCL contacts, for bodies released above a support.
//
//   engine::Body moving[2] = {{&plate_shape, plate_pose, 7}, {&apple_shape, apple_pose, 9}};
//   engine::Body others[n] = ...;                         // everything that stays put
//   engine::DropResult r = engine::drop_to_rest(moving, 2, others, n, engine::DropConfig{});
//   // r.dy: how far the moving set fell (<= 0); r.rested: it came to rest on a contact
//
// The moving bodies fall together (a receptacle with its contents) under gravity with a fixed
// time step and a bounded number of substeps. After each substep the contacts between the
// moving set and the others are collected (FCL, sorted by (id_a, id_b) by engine::collide) and
// resolved: a contact whose normal is mostly vertical pushes the set up by its depth and
// stops it (velocity 0: the set is asleep); a mostly horizontal contact means the set is
// blocked sideways, so it goes back to the last contact-free height and sleeps. Objects
// never tip, slide or bounce (the kitchen never tilts objects). Same inputs, same bits.
#pragma once

#include <cstdint>

#include "engine/collision.h"
#include "engine/math.h"
#include "engine/shape.h"

namespace engine {

struct Body {
  const Compound* shape;
  Pose pose;
  std::uint16_t id;
};

struct DropConfig {
  float gravity = 9.81f;     // m/s^2
  float dt = 1.0f / 240.0f;  // s per substep
  // Substeps before giving up: 2 cm of free fall takes 16 substeps at 240 Hz; past the
  // limit the set stops where it is and rested = false.
  int max_substeps = 64;
};

struct DropResult {
  float dy;      // total vertical displacement of the moving set (<= 0)
  float speed;   // |vertical speed| at the end (0 when rested)
  int substeps;  // substeps taken
  int contacts;  // contacts seen at the resting substep
  bool rested;
};

DropResult drop_to_rest(const Body* moving, int num_moving, const Body* others, int num_others,
                        const DropConfig& cfg);

}  // namespace engine
