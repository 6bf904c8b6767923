// kitchen::Data: everything that changes in a kitchen episode, as one plain struct.
//
//   kitchen::Data d;                             // trivially copyable (~10 KB), no heap
//   kitchen::reset(m, d, seed);                  // kitchen/step.h
//   uint64_t h = kitchen::hash(d);               // every field, incl. the RNG and caches
//   kitchen::Data e = d;                         // a copy steps identically
//   kitchen::diff_fields(d, e, [](const char* field, int index) { ... });  // first diffs
//
// Fields are declared once in two X-macro lists: per-object arrays (indexed by object id,
// kMaxObjects long; entries past m.num_objects stay zero) and scalars. That one list drives
// clearing, hashing and the field-level diff. Conventions:
//   pose: object frame origin = centre of its bounds; rotation is always identity (objects
//     are never tilted) but kept as a quaternion for the renderer.
//   temperature: 0 = RoomTemp, 1 = Hot, 2 = Cold.
//   open_fraction: 0 closed .. 1 fully open; the door angle is open_fraction * 90 degrees.
//   agent: cell (ix, iz) of the 19x19 grid (model.h), yaw index 0..3 = North(+z), East(+x),
//     South, West; pitch index 0..4 = -60,-30,0,+30,+60 degrees, POSITIVE = LOOKING DOWN
//     (AI2-THOR's horizon convention); LookDown increases the index.
//   parent: the receptacle the object rests on/in, derived from geometry (kNone: none/held).
//   aabb: world bounds cache, refreshed whenever the object moves.
#pragma once

#include <cstdint>

#include "arena/fixed_vector.h"
#include "engine/math.h"
#include "engine/rng.h"
#include "kitchen/catalog.h"
#include "kitchen/model.h"

namespace kitchen {

// clang-format off
#define LK_OBJECT_FIELDS(X)                                                         \
  X(type, ObjectType)          /* catalog type (copied from the model at reset) */  \
  X(active, std::uint8_t)      /* exists in the world (slice slots start at 0) */   \
  X(pose, engine::Pose)                                                             \
  X(vel, engine::Vec3)         /* linear velocity, m/s (only while settling) */     \
  X(aabb, engine::Aabb)        /* world bounds cache */                             \
  X(held, std::uint8_t)                                                             \
  X(parent, std::uint16_t)                                                          \
  X(toggled, std::uint8_t)     /* on (burner: lit by its knob) */                   \
  X(open, std::uint8_t)                                                             \
  X(open_fraction, float)                                                           \
  X(cooked, std::uint8_t)                                                           \
  X(sliced, std::uint8_t)                                                           \
  X(broken, std::uint8_t)                                                           \
  X(filled, std::uint8_t)      /* filledWithLiquid */                               \
  X(dirty, std::uint8_t)                                                            \
  X(temperature, std::uint8_t) /* 0 RoomTemp, 1 Hot, 2 Cold */                      \
  X(heat_steps, std::uint16_t) /* steps heated in total (cooking counter) */        \
  X(warm_steps, std::uint16_t) /* steps since last heated while Hot */              \
  X(cold_steps, std::uint16_t) /* consecutive steps inside a closed fridge */

#define LK_SCALAR_FIELDS(X)                                                         \
  X(rng, engine::Rng)                                                               \
  X(step_count, std::uint32_t)                                                      \
  X(spawn, std::uint16_t)      /* index 0..80 of the spawn position */              \
  X(agent_ix, std::int8_t)                                                          \
  X(agent_iz, std::int8_t)                                                          \
  X(agent_yaw, std::uint8_t)                                                        \
  X(agent_pitch, std::uint8_t)                                                      \
  X(held_id, std::uint16_t)    /* kNone when the hand is empty */                   \
  X(done, std::uint8_t)                                                             \
  X(success, std::uint8_t)                                                          \
  X(last_failure, std::uint8_t)                                                     \
  X(visible, VisibleList)      /* ordered targets for interactions */
// clang-format on

using VisibleList = arena::FixedVector<std::uint16_t, kMaxVisible>;

struct Data {
#define LK_X(name, T) T name[kMaxObjects];
  LK_OBJECT_FIELDS(LK_X)
#undef LK_X
#define LK_X(name, T) T name;
  LK_SCALAR_FIELDS(LK_X)
#undef LK_X
};

// Zeroes every field (all bytes, padding included).
void clear(Data& d);
// Hash of every field in declaration order (object arrays over all kMaxObjects entries).
std::uint64_t hash(const Data& d);
// Calls f(field_name, index) for every differing element (index -1 for scalars), in field
// order; returns the number of differences. f may be null-like (see the template).
using DiffCallback = void (*)(void* ctx, const char* field, int index);
int diff_fields(const Data& a, const Data& b, DiffCallback f, void* ctx);
template <class F>
int diff_fields(const Data& a, const Data& b, F&& f) {
  return diff_fields(
      a, b, [](void* c, const char* field, int index) { (*static_cast<F*>(c))(field, index); }, &f);
}
// "pose[12]" style description of the first difference, or "" when equal.
const char* first_difference(const Data& a, const Data& b, char* buf, int buf_size);

}  // namespace kitchen
