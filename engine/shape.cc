// Bounds of primitives and compounds (posed owners are translated and yawed, never tilted).
#include "engine/shape.h"

#include <algorithm>
#include <cmath>

namespace engine {

Aabb world_aabb(const Primitive& p, const Pose& pose) {
  const Vec3 c = transform(pose, p.local);
  // |R| * half: exact for the axis-permuting rotations the kitchen uses.
  const Vec3 ex = rotate(pose.q, {p.half.x, 0, 0});
  const Vec3 ey = rotate(pose.q, {0, p.half.y, 0});
  const Vec3 ez = rotate(pose.q, {0, 0, p.half.z});
  const Vec3 h{std::fabs(ex.x) + std::fabs(ey.x) + std::fabs(ez.x),
               std::fabs(ex.y) + std::fabs(ey.y) + std::fabs(ez.y),
               std::fabs(ex.z) + std::fabs(ey.z) + std::fabs(ez.z)};
  return {c - h, c + h};
}

Aabb world_aabb(const Compound& c, const Pose& pose) {
  Aabb out{{0, 0, 0}, {0, 0, 0}};
  bool first = true;
  for (const Primitive& p : c) {
    const Aabb b = world_aabb(p, pose);
    if (first) {
      out = b;
      first = false;
      continue;
    }
    out.lo = {std::min(out.lo.x, b.lo.x), std::min(out.lo.y, b.lo.y), std::min(out.lo.z, b.lo.z)};
    out.hi = {std::max(out.hi.x, b.hi.x), std::max(out.hi.y, b.hi.y), std::max(out.hi.z, b.hi.z)};
  }
  return out;
}

Aabb local_aabb(const Compound& c) {
  return world_aabb(c, pose_identity());
}

}  // namespace engine
