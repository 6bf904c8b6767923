// The world rules behind step(): placement, slicing, containment and effects over time,
// and the queries on the object tree they use.
//
//   if (kitchen::place_held(m, d, receptacle)) ...   // Put: free pose found, object released
//   kitchen::apply_slice(m, d, id);                  // id's slices appear, id keeps its end
//   kitchen::apply_time_rules(m, d);                 // heat, cook, chill, clean, fill
//
// Used by kitchen/step.cc and by tests that set up states directly. Every constant here is
// documented in docs/kitchen.md "State rules".
#pragma once

#include "engine/math.h"
#include "kitchen/data.h"
#include "kitchen/model.h"

namespace kitchen {

// Steps of heating until a cookable object is cooked (the potato in a pot on a lit burner
// cooks on the 5th heated step; a bread slice in a toaster that is on toasts the same way).
inline constexpr int kCookSteps = 5;
// Consecutive steps inside a closed fridge until an object is Cold.
inline constexpr int kChillSteps = 5;
// Steps without heating (or chilling) until a Hot (or Cold) object is back at RoomTemp.
inline constexpr int kRoomSteps = 20;
// Candidate positions per region tried by Put: a 9 x 9 grid over the region, nearest to its
// centre first. Past them Put fails with NoRoom.
inline constexpr int kPlacementGrid = 9;
// Put releases the object this far above its resting pose; it falls onto the support under
// gravity (engine/contact_solver.h) within the same step.
inline constexpr float kDropHeight = 0.02f;

// Puts the held object (and what it carries) into/onto `receptacle` at the first free pose.
// Returns false (world unchanged) when no candidate pose is free.
bool place_held(const Model& m, Data& d, int receptacle);
// Slices object id: activates its slice slots laid side by side along x where it was, and
// keeps id as the end piece (sliced = 1, shrunk to a slice's shape).
void apply_slice(const Model& m, Data& d, int id);
// Moves id and every object it carries by delta (bounds refreshed).
void move_with_contents(const Model& m, Data& d, int id, engine::Vec3 delta);
// One step of heat, cooking, chilling, warming back, cleaning and filling.
void apply_time_rules(const Model& m, Data& d);

// The current collision shape of object id (a sliced object keeps only its end piece).
const engine::Compound& object_shape(const Model& m, const Data& d, int id);
// True when id is inside a closed openable receptacle (at any depth).
bool inside_closed(const Model& m, const Data& d, int id);
// True when `anc` is id's parent, grandparent, ...
bool is_ancestor(const Data& d, int anc, int id);
// True when id is carried: some ancestor of it is held.
bool held_ancestor(const Data& d, int id);
// Recomputes d.aabb[id] from the current pose and shape.
void refresh_bounds(const Model& m, Data& d, int id);
// Recomputes d.parent for every object from geometry (docs/kitchen.md "Containment").
void update_containment(const Model& m, Data& d);

}  // namespace kitchen
