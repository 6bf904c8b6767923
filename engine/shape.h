// Shapes built from FCL-friendly primitives: boxes, upright cylinders, spheres.
//
//   engine::Primitive box = engine::make_box({0.1f, 0.05f, 0.1f}, {0, 0.05f, 0});
//   engine::Compound c;  c.push_back(box);               // a compound of up to kMaxPrimitives
//   engine::Aabb w = engine::world_aabb(c, pose);          // bounds of the posed compound
//
// Plain data (trivially copyable) so shapes can sit in the immutable kitchen Model and be
// read by the renderer. Conventions: y is up; a Cylinder's axis is local +y (FCL's is +z,
// engine/collision.cc rotates it); `half` is the half extent along each local axis, so a
// cylinder has half = {r, h/2, r} and a sphere half = {r, r, r}.
#pragma once

#include <cstdint>

#include "arena/fixed_vector.h"
#include "engine/math.h"

namespace engine {

enum class ShapeKind : std::uint8_t { Box = 0, Cylinder = 1, Sphere = 2 };

struct Primitive {
  ShapeKind kind;
  Vec3 half;   // half extents along the local axes (see header comment)
  Vec3 local;  // centre in the owner's frame (primitives are never rotated in their owner)
};

// Primitives per compound: the most detailed shape (the toaster: base, 3 walls between two
// slots, front, back, top rim) needs 7; past it push_back throws arena::CapacityError.
inline constexpr int kMaxPrimitives = 8;
using Compound = arena::FixedVector<Primitive, kMaxPrimitives>;

inline Primitive make_box(Vec3 half, Vec3 local) {
  return {ShapeKind::Box, half, local};
}
inline Primitive make_cylinder(float radius, float half_height, Vec3 local) {
  return {ShapeKind::Cylinder, {radius, half_height, radius}, local};
}
inline Primitive make_sphere(float radius, Vec3 local) {
  return {ShapeKind::Sphere, {radius, radius, radius}, local};
}

// Bounds of one primitive / a compound at a translation-only or yaw-only pose. Owners in
// loadkit are never tilted, so the box of the rotated primitive is exact for multiples of 90°.
Aabb world_aabb(const Primitive& p, const Pose& pose);
Aabb world_aabb(const Compound& c, const Pose& pose);
// Bounding box of a compound in its own frame.
Aabb local_aabb(const Compound& c);

}  // namespace engine
