// Low-poly meshes for every object of a kitchen, built once from the Model.
//
//   arena::Arena mem(kitchen::kMeshArenaBytes, "kitchen-meshes");
//   kitchen::KitchenMeshes km;
//   kitchen::build_meshes(m, mem, km);
//   const engine::Mesh& body = km.obj[id].part[kitchen::kPartBody];
//
// Each object has a few parts; the renderer picks which ones to draw from the object's
// state (kitchen/render.h). Furniture bodies are drawn from their collision primitives
// (what you see is what blocks you), plus details (doors, spouts, slots, knobs); small
// objects get recognizable shapes (a loaf, a knife with a handle, a cup with a handle).
// Material slots in every mesh: 0 main, 1 secondary, 2 dark detail, 3 state (glow,
// water, lit interior) -- kitchen/appearance.h colours them.
#pragma once

#include <cstddef>
#include <cstdint>

#include "arena/arena.h"
#include "engine/math.h"
#include "engine/raster.h"
#include "kitchen/model.h"

namespace kitchen {

enum MeshPart : std::uint8_t {
  kPartBody = 0,  // the whole object (always, unless replaced by sliced/broken)
  kPartSliced,    // replaces the body once sliced (the kept end piece)
  kPartBroken,    // replaces the body once broken (cracked egg)
  kPartDoor,      // openable: drawn rotated about the hinge by the open fraction
  kPartOn,        // drawn only while toggled on (water stream, lever down)
  kPartOff,       // drawn only while off (lever up)
  kPartFilled,    // drawn only while filled (water surface)
  kNumMeshParts
};

// Material slots per object (see the header comment).
inline constexpr int kMaterialsPerObject = 4;
// Arena bytes for all meshes of one kitchen: measured use is far below (tests check the
// high-water mark); past it build_meshes throws arena::ArenaOverflow.
inline constexpr std::size_t kMeshArenaBytes = std::size_t{4} << 20;

struct ObjectMeshes {
  engine::Mesh part[kNumMeshParts];  // num_triangles == 0: the object has no such part
  engine::Pose hinge;                // door: hinge frame in the object frame (door closed)
};

struct KitchenMeshes {
  ObjectMeshes obj[kMaxObjects];
  std::uint32_t total_triangles = 0;
};

void build_meshes(const Model& m, arena::Arena& mem, KitchenMeshes& out);

// Unit direction (axis-aligned, horizontal) an object's front faces: towards the room
// centre along its dominant axis. Doors, spouts, knobs and slots are placed on it.
engine::Vec3 front_direction(const ObjectSpec& s);

}  // namespace kitchen
