// MeshBuilder: low-poly primitives (boxes, cylinders, ellipsoids, cones) into one Mesh.
//
//   engine::MeshBuilder b(scratch, 2048, 4096);    // capacities: vertices, triangles
//   b.box({0, 0.4f, 0}, {0.3f, 0.4f, 0.3f}, kBody);               // centre, half extents
//   b.cylinder({0, 0.9f, 0}, 0.05f, 0.1f, 8, kHandle);            // y-axis cylinder
//   b.set_transform(hinge_pose);                    // later parts are placed by this pose
//   engine::Mesh mesh = b.finish(assets_arena);     // exact-size copy + normals
//
// Triangles are counter-clockwise seen from outside (what raster_draw keeps); `inward`
// variants flip them, for rooms seen from inside. Trig is detmath, so meshes are
// bit-identical everywhere. Capacity overflow throws arena::CapacityError.
#pragma once

#include <cstdint>

#include "arena/arena.h"
#include "engine/math.h"
#include "engine/raster.h"

namespace engine {

class MeshBuilder {
 public:
  MeshBuilder(arena::Arena& scratch, int max_vertices, int max_triangles);

  // Pose applied to every part added after this call (identity at start).
  void set_transform(const Pose& p) { xf_ = p; }

  void box(Vec3 center, Vec3 half, std::uint16_t material, bool inward = false);
  // Axis along local y; `segments` sides; capped at both ends unless open.
  void cylinder(Vec3 center, float radius, float half_height, int segments, std::uint16_t material,
                bool open_top = false);
  // Tapered cylinder (frustum): bottom radius r0, top radius r1 (0 = cone).
  void frustum(Vec3 center, float r0, float r1, float half_height, int segments,
               std::uint16_t material, std::uint16_t cap_material);
  // Ellipsoid with radii (rx, ry, rz), `rings` latitude bands, `segments` longitudes.
  void ellipsoid(Vec3 center, Vec3 radii, int rings, int segments, std::uint16_t material);
  // One quad a, b, c, d (counter-clockwise from the visible side).
  void quad(Vec3 a, Vec3 b, Vec3 c, Vec3 d, std::uint16_t material);

  int num_vertices() const { return nv_; }
  int num_triangles() const { return nt_; }

  // Copies the mesh into `out` (vertices, triangles, normals) and resets the builder.
  Mesh finish(arena::Arena& out);

 private:
  std::uint16_t vertex(Vec3 p);
  void tri(std::uint16_t a, std::uint16_t b, std::uint16_t c, std::uint16_t m);
  // The vertex indices of one side of a ring around the local y axis: the two axis centres,
  // the side's bottom and top vertices at the previous angle and at this one.
  struct RingSide {
    std::uint16_t bottom_centre, top_centre, prev_bottom, prev_top, bottom, top;
  };
  // Makes the axis centres, then walks `segments` sides of radius r0 at the bottom and r1
  // at the top (the last side closes on the first vertices), calling side(RingSide) per side.
  template <typename Side>
  void ring(Vec3 center, float r0, float r1, float half_height, int segments, Side&& side);
  Vec3* v_;
  MeshTriangle* t_;
  int nv_ = 0, nt_ = 0, max_v_, max_t_;
  Pose xf_ = pose_identity();
};

}  // namespace engine
