// Renders a kitchen Data into the agent's 300x300 frame (gray + instance ids, RGB on demand).
//
//   kitchen::Renderer r;
//   kitchen::renderer_init(r, m);                   // meshes + buffers, the only allocations
//   kitchen::render(m, d, r);                       // r.gray, r.ids (object id + 1, 0 = none)
//   kitchen::render(m, d, r, rgb);                  // also RGB (PNG output), 3*300*300 bytes
//
// What is drawn: every active object that is not inside-and-hidden (occlusion does that),
// with the mesh parts its state selects (kitchen/mesh.h) and colours from
// kitchen/appearance.h. A held object (and what rests in it) is drawn at the hand: in
// front of the camera, low and to the right (kHandOffset), so it stays in view whatever
// the pitch. The camera is kitchen::camera(m, d).
#pragma once

#include <cstddef>
#include <cstdint>

#include "arena/arena.h"
#include "engine/raster.h"
#include "kitchen/data.h"
#include "kitchen/mesh.h"
#include "kitchen/model.h"

namespace kitchen {

// Where a held object is drawn, in the camera basis (right, up, forward), metres.
inline constexpr engine::Vec3 kHandOffset{0.18f, -0.2f, 0.42f};

struct Renderer {
  arena::Arena mem;              // meshes + frame buffers, sized at init
  const Model* model = nullptr;  // the model the meshes were built for
  KitchenMeshes meshes;
  engine::Raster raster;
  engine::Material palette[kMaxObjects][kMaterialsPerObject];
  std::uint8_t* gray = nullptr;  // kImageSize^2, BT.601 luma
  std::uint16_t* ids = nullptr;  // kImageSize^2, object id + 1 (0 = background)
  // raster slots [slot_begin[v], slot_begin[v + 1]) belong to instance v (object id + 1;
  // 0 = background): objects are drawn one after the other, so each one's slots are
  // contiguous and a run of one object's pixels is a run of tags inside one range
  std::uint16_t slot_begin[kMaxObjects + 2];
};

// Per-object pixel statistics of one frame (index = object id + 1; 0 = background).
struct InstanceStats {
  std::uint32_t count[kMaxObjects + 1];
  std::int16_t x0[kMaxObjects + 1], y0[kMaxObjects + 1];  // bounding box, inclusive
  std::int16_t x1[kMaxObjects + 1], y1[kMaxObjects + 1];  // exclusive
};

void renderer_init(Renderer& r, const Model& m);
// Draws d into r.gray and r.ids (and rgb when non-null). Never allocates.
void render(const Model& m, const Data& d, Renderer& r, std::uint8_t* rgb = nullptr);
// The two halves of render(), for profiling: rasterize, then resolve into r.gray/r.ids.
void render_raster(const Model& m, const Data& d, Renderer& r);
// Fills stats (when non-null) and r.ids (when write_ids) in one run-length pass over the
// tag buffer. The training path skips r.ids: only the per-object stats feed the observation.
void render_resolve(Renderer& r, std::uint8_t* rgb = nullptr, InstanceStats* stats = nullptr,
                    bool write_ids = true);
// The pose an object is drawn at (the hand pose for held objects and their contents).
engine::Pose draw_pose(const Model& m, const Data& d, int id);

}  // namespace kitchen
