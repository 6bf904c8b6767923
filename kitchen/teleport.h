// Teleport navigation for the interaction-dataset tool only (AI2-THOR's TeleportFull).
//
//   kitchen::Data d;  kitchen::reset_at_spawn(m, d, seed, 40);
//   if (kitchen::teleport_to(m, d, id)) {       // agent now sees id within 1.5 m
//     int k = kitchen::visible_slot(d, id);     // its index in d.visible for an Action
//     kitchen::step(m, d, kitchen::make_action(kitchen::ActionType::Pickup, k));
//   }
//
// The agents never teleport (they use step()); agent/dataset.cc does, because the paper's
// dataset collects object interactions, not navigation. The viewpoint is the first
// (cell, yaw, pitch) in a fixed order: walkable cells by squared distance of the cell centre
// to the object's bounds centre, then cell index; yaw 0..3; pitch level first, then
// +30, -30, +60, -60 degrees. A viewpoint qualifies when the object is in the geometric
// d.visible and within kMaxInteractDist of the eye (the same test the solvers' go_to ends
// on). A held object rides along to the new hand position, d.visible is refreshed
// geometrically, and nothing else changes: no step is counted and no time rule runs.
#pragma once

#include "kitchen/data.h"
#include "kitchen/model.h"

namespace kitchen {

// Places the agent at the first qualifying viewpoint of object id. Returns false (d
// unchanged) when there is none, or when id is not an active object of m.
bool teleport_to(const Model& m, Data& d, int id);

// Index of id in d.visible, or -1.
int visible_slot(const Data& d, int id);

}  // namespace kitchen
