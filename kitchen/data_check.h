// Checks that a kitchen::Data read from bytes (a Python state snapshot, a saved episode
// state) is one the kitchen can be in, before anything steps or draws it: a checksum proves
// the bytes are the ones written, not that they hold a valid state.
//
//   kitchen::Data d;  std::memcpy(&d, bytes, sizeof d);
//   std::string why;
//   if (!kitchen::check_data(m, d, &why)) throw StateError("bad state: " + why);  // one line
//
// What is checked: every index (types, parents, held object, visible list, grid cell,
// spawn, yaw, pitch, failure code) is in range; flags are 0 or 1; the entries past the
// model's objects are as reset leaves them; the objects are the model's, furniture is
// where the layout put it, every pose is finite, unrotated and inside the room; open
// fractions lie in [0, 1]; the bounds and containment caches equal a recomputation from
// the poses; at most one object is held; slice slots exist exactly when their object is
// sliced; the step counter is within the model's step limit.
#pragma once

#include <string>

#include "kitchen/data.h"
#include "kitchen/model.h"

namespace kitchen {

// True when d passes every check above; otherwise false and *why names the first failing
// field and object ("parent[12] = 300 is not an object").
bool check_data(const Model& m, const Data& d, std::string* why);

}  // namespace kitchen
