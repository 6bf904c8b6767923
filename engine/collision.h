// Narrow-phase collision between posed primitives and compounds, on FCL.
//
//   if (engine::overlap(a, pose_a, b, pose_b)) ...          // any contact at all
//   engine::ContactList contacts;
//   engine::collide(a, pose_a, id_a, b, pose_b, id_b, contacts);  // contact points, sorted
//
// Every FCL call runs inside an arena::HeapRedirect over a fixed per-thread scratch arena,
// so it performs no real heap allocation (FCL's shape-shape collide builds small local
// std::vectors; see DESIGN.md "Memory rules"). Only primitive shapes are used and the GJK
// solver is FCL's built-in one (GST_INDEP), so libccd's EPA (which calls malloc) is never
// reached. The scratch arena is created on the first call (one heap allocation); call
// engine::warm_up_collision() at start-up to make that happen outside measured code.
#pragma once

#include <cstdint>

#include "arena/fixed_vector.h"
#include "engine/math.h"
#include "engine/shape.h"

namespace engine {

struct Contact {
  std::uint16_t id_a, id_b;  // owner ids as given by the caller (id_a < id_b after sorting)
  Vec3 point;                // world contact point
  Vec3 normal;               // from a to b
  float depth;               // penetration depth (>= 0)
};

// Contacts kept per query: a resting box on a box gives at most 4 in FCL's box-box; past it
// extra contacts are dropped (the deepest are kept) and `truncated` is set.
inline constexpr int kMaxContacts = 32;
struct ContactList {
  arena::FixedVector<Contact, kMaxContacts> items;
  bool truncated = false;
};

// True when the two posed primitives touch or overlap (FCL boolean query).
bool overlap(const Primitive& a, const Pose& pa, const Primitive& b, const Pose& pb);
// Any pair of primitives of the two compounds overlaps (AABB pre-test first).
bool overlap(const Compound& a, const Pose& pa, const Compound& b, const Pose& pb);
// Appends the contacts between two compounds; returns how many were added. Contacts of one
// call are ordered by (id_a, id_b, primitive pair) so the list order never depends on FCL.
int collide(const Compound& a, const Pose& pa, std::uint16_t id_a, const Compound& b,
            const Pose& pb, std::uint16_t id_b, ContactList& out);
// Stable insertion sort of a contact list by (id_a, id_b): for lists gathered over many pairs.
void sort_contacts(ContactList& list);
// Deepest penetration between two compounds (0 when apart): used by invariant tests.
float max_penetration(const Compound& a, const Pose& pa, const Compound& b, const Pose& pb);

// Creates the per-thread scratch arena (the only heap allocation of this module).
void warm_up_collision();

}  // namespace engine
