// Small plain-data vector math for state structs: Vec3, Quat, Pose.
//
//   engine::Pose p{{1, 0, 2}, engine::quat_from_yaw(engine::detmath::kHalfPi)};
//   engine::Vec3 w = engine::transform(p, {0, 0, 1});     // local -> world
//   engine::Vec3 l = engine::inverse_transform(p, w);      // world -> local
//
// Plain structs (trivially copyable) so that they can live in hashed, memcpy'd Data.
// Rotations are built with detmath, never libm. Convention: y is up; yaw rotates about
// +y; the agent at yaw 0 faces North = +z.
#pragma once

#include <cmath>

#include "engine/detmath.h"

namespace engine {

struct Vec3 {
  float x, y, z;
};
inline Vec3 operator+(Vec3 a, Vec3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Vec3 operator-(Vec3 a, Vec3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Vec3 operator-(Vec3 a) {
  return {-a.x, -a.y, -a.z};
}
inline Vec3 operator*(Vec3 a, float s) {
  return {a.x * s, a.y * s, a.z * s};
}
inline Vec3 operator*(float s, Vec3 a) {
  return a * s;
}
inline bool operator==(Vec3 a, Vec3 b) {
  return a.x == b.x && a.y == b.y && a.z == b.z;
}
inline float dot(Vec3 a, Vec3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline Vec3 mul(Vec3 a, Vec3 b) {
  return {a.x * b.x, a.y * b.y, a.z * b.z};
}
inline float length(Vec3 a) {
  return std::sqrt(dot(a, a));
}
inline Vec3 normalize(Vec3 a) {
  const float l = length(a);
  return l > 0 ? a * (1.0f / l) : Vec3{0, 0, 0};
}

// Unit quaternion (w, x, y, z).
struct Quat {
  float w, x, y, z;
};
inline Quat quat_identity() {
  return {1, 0, 0, 0};
}
inline Quat operator*(Quat a, Quat b) {
  return {
      a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
      a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
inline Quat conjugate(Quat q) {
  return {q.w, -q.x, -q.y, -q.z};
}
inline Quat quat_from_axis_angle(Vec3 axis, double angle) {
  const Vec3 n = normalize(axis);
  const float s = static_cast<float>(detmath::sin(0.5 * angle));
  const float c = static_cast<float>(detmath::cos(0.5 * angle));
  return {c, n.x * s, n.y * s, n.z * s};
}
inline Quat quat_from_yaw(double yaw) {
  return quat_from_axis_angle({0, 1, 0}, yaw);
}
inline Vec3 rotate(Quat q, Vec3 v) {
  // v' = v + 2w (u x v) + 2 u x (u x v), u = (x, y, z)
  const Vec3 u{q.x, q.y, q.z};
  const Vec3 t = cross(u, v) * 2.0f;
  return v + t * q.w + cross(u, t);
}
inline Quat normalize(Quat q) {
  const float l = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return l > 0 ? Quat{q.w / l, q.x / l, q.y / l, q.z / l} : quat_identity();
}

struct Pose {
  Vec3 p;
  Quat q;
};
inline Pose pose_identity() {
  return {{0, 0, 0}, quat_identity()};
}
inline Vec3 transform(const Pose& a, Vec3 v) {
  return rotate(a.q, v) + a.p;
}
inline Vec3 inverse_transform(const Pose& a, Vec3 v) {
  return rotate(conjugate(a.q), v - a.p);
}
inline Pose compose(const Pose& a, const Pose& b) {
  return {transform(a, b.p), a.q * b.q};
}
inline Pose inverse(const Pose& a) {
  const Quat c = conjugate(a.q);
  return {rotate(c, -a.p), c};
}

// Axis-aligned box.
struct Aabb {
  Vec3 lo, hi;
};
inline bool overlaps(const Aabb& a, const Aabb& b) {
  return a.lo.x <= b.hi.x && b.lo.x <= a.hi.x && a.lo.y <= b.hi.y && b.lo.y <= a.hi.y &&
         a.lo.z <= b.hi.z && b.lo.z <= a.hi.z;
}
inline bool contains(const Aabb& a, Vec3 p) {
  return p.x >= a.lo.x && p.x <= a.hi.x && p.y >= a.lo.y && p.y <= a.hi.y && p.z >= a.lo.z &&
         p.z <= a.hi.z;
}

}  // namespace engine
