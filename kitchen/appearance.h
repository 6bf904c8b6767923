// Colours of every object, following its state.
//
//   engine::Material pal[kitchen::kMaterialsPerObject];
//   kitchen::object_palette(m, d, id, pal);     // slots: 0 main, 1 secondary, 2 dark, 3 state
//
// Why per state: the agent sees only pixels, so every state the tasks depend on must change
// what an object looks like. cooked -> browned; dirty -> brown spots; toggled on -> the
// burner element, toaster slots, microwave cavity, coffee light glow (emissive, not
// shaded); filled -> blue water (the water part is drawn, kitchen/mesh.h); Geometry-based
// states (open door, sliced piece, broken egg, lever, water stream) are chosen by the
// renderer from the mesh parts. See docs/rendering.md "State appearances".
#pragma once

#include "engine/raster.h"
#include "kitchen/data.h"
#include "kitchen/mesh.h"
#include "kitchen/model.h"

namespace kitchen {

void object_palette(const Model& m, const Data& d, int id,
                    engine::Material out[kMaterialsPerObject]);

}  // namespace kitchen
