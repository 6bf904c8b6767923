// FCL narrow phase for posed primitives, run inside a heap redirect (see collision.h).
#include "engine/collision.h"

#include <algorithm>

// FCL's header-only box-box code (instantiated in this file) trips gcc 12's
// -Wmaybe-uninitialized false positive on an Eigen temporary; our code is otherwise clean.
#if !defined(__clang__)  // clang has no such warning group (-Werror in the fuzz build)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_request.h>
#include <fcl/narrowphase/collision_result.h>
#include <fcl/narrowphase/detail/collision_func_matrix.h>
#include <fcl/narrowphase/detail/gjk_solver_indep.h>

#include "arena/arena.h"
#include "arena/heap_redirect.h"

namespace engine {

namespace {

// Scratch for FCL's internal vectors during one query: measured use is a few hundred bytes
// per box-box call (DESIGN.md); 256 KiB leaves room for any nesting. Overflow throws
// arena::ArenaOverflow naming this arena.
constexpr std::size_t kCollisionScratchBytes = 256 << 10;

arena::Arena& scratch() {
  thread_local arena::Arena a(kCollisionScratchBytes, "collision scratch");
  return a;
}

fcl::Transform3f to_fcl(const Primitive& p, const Pose& pose) {
  fcl::Transform3f tf = fcl::Transform3f::Identity();
  const Eigen::Quaternionf q(pose.q.w, pose.q.x, pose.q.y, pose.q.z);
  Eigen::Matrix3f r = q.toRotationMatrix();
  if (p.kind == ShapeKind::Cylinder) {
    // FCL cylinders run along local z; ours along y: rotate z onto y (-90° about x).
    Eigen::Matrix3f z_to_y;
    z_to_y << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    r = r * z_to_y;
  }
  tf.linear() = r;
  const Vec3 c = transform(pose, p.local);
  tf.translation() = Eigen::Vector3f(c.x, c.y, c.z);
  return tf;
}

// Calls f(shape) with a stack-built FCL shape of p's kind (fcl::Boxf, Cylinderf or Spheref).
template <class F>
auto with_fcl_shape(const Primitive& p, F&& f) {
  switch (p.kind) {
    case ShapeKind::Box:
      return f(fcl::Boxf(2 * p.half.x, 2 * p.half.y, 2 * p.half.z));
    case ShapeKind::Cylinder:
      return f(fcl::Cylinderf(p.half.x, 2 * p.half.y));
    case ShapeKind::Sphere:
    default:
      return f(fcl::Spheref(p.half.x));
  }
}

// What fcl::collide(geometry, tf, geometry, tf, request, result) does for two shapes with
// GST_INDEP: a fresh GJKSolver_indep with the request's tolerance, then the function its
// collision matrix holds for the pair, ShapeShapeCollide<A, B>. Called directly so that only
// our 3 x 3 shape pairs are instantiated: fcl::collide<float> instantiates FCL's whole
// matrix (every BVH, octree and shape pair, for both GJK solvers), which made this one file
// most of the build (clang ASan+UBSan: 199 s for the file, 175 s of it in the backend,
// -ftime-trace; 21 s now).
template <class A, class B>
std::size_t collide_shapes(const A& a, const fcl::Transform3f& ta, const B& b,
                           const fcl::Transform3f& tb, const fcl::CollisionRequestf& req,
                           fcl::CollisionResultf& res) {
  using Solver = fcl::detail::GJKSolver_indep<float>;
  Solver solver;
  solver.gjk_tolerance = req.gjk_tolerance;
  solver.epa_tolerance = req.gjk_tolerance;
  return fcl::detail::ShapeShapeCollide<A, B, Solver>(&a, ta, &b, tb, &solver, req, res);
}

// One FCL query between two primitives; contacts (if wanted) appended to out.
int query(const Primitive& a, const Pose& pa, const Primitive& b, const Pose& pb,
          bool want_contacts, std::uint16_t id_a, std::uint16_t id_b, ContactList* out,
          float* max_depth) {
  arena::HeapRedirect redirect(scratch(), "engine::collision query");
  fcl::CollisionRequestf req(want_contacts ? kMaxContacts : 1, want_contacts);
  fcl::CollisionResultf res;
  const fcl::Transform3f ta = to_fcl(a, pa), tb = to_fcl(b, pb);
  const std::size_t n = with_fcl_shape(a, [&](const auto& sa) {
    return with_fcl_shape(b,
                          [&](const auto& sb) { return collide_shapes(sa, ta, sb, tb, req, res); });
  });
  if (!want_contacts) return n > 0 ? 1 : 0;
  int added = 0;
  for (std::size_t i = 0; i < res.numContacts(); ++i) {
    const fcl::Contactf& c = res.getContact(i);
    const float depth = std::max(0.0f, static_cast<float>(c.penetration_depth));
    if (max_depth != nullptr) *max_depth = std::max(*max_depth, depth);
    if (out == nullptr) continue;
    Contact k{id_a,
              id_b,
              {c.pos.x(), c.pos.y(), c.pos.z()},
              {c.normal.x(), c.normal.y(), c.normal.z()},
              depth};
    if (!out->items.try_push_back(k)) {
      out->truncated = true;
      // keep the deepest: replace the shallowest if this one is deeper (first wins ties)
      int worst = 0;
      for (int j = 1; j < static_cast<int>(out->items.size()); ++j)
        if (out->items[j].depth < out->items[worst].depth) worst = j;
      if (out->items[worst].depth < depth) out->items[worst] = k;
      continue;
    }
    ++added;
  }
  return added;
}

}  // namespace

void warm_up_collision() {
  (void)scratch();
}

bool overlap(const Primitive& a, const Pose& pa, const Primitive& b, const Pose& pb) {
  if (!overlaps(world_aabb(a, pa), world_aabb(b, pb))) return false;
  return query(a, pa, b, pb, false, 0, 0, nullptr, nullptr) > 0;
}

bool overlap(const Compound& a, const Pose& pa, const Compound& b, const Pose& pb) {
  if (!overlaps(world_aabb(a, pa), world_aabb(b, pb))) return false;
  for (const Primitive& x : a)
    for (const Primitive& y : b)
      if (overlap(x, pa, y, pb)) return true;
  return false;
}

int collide(const Compound& a, const Pose& pa, std::uint16_t id_a, const Compound& b,
            const Pose& pb, std::uint16_t id_b, ContactList& out) {
  // canonical order: the lower id is always body a, so the list never depends on call order
  if (id_b < id_a) return collide(b, pb, id_b, a, pa, id_a, out);
  if (!overlaps(world_aabb(a, pa), world_aabb(b, pb))) return 0;
  int added = 0;
  for (const Primitive& x : a)
    for (const Primitive& y : b) {
      if (!overlaps(world_aabb(x, pa), world_aabb(y, pb))) continue;
      added += query(x, pa, y, pb, true, id_a, id_b, &out, nullptr);
    }
  return added;
}

void sort_contacts(ContactList& list) {
  auto& v = list.items;
  for (std::size_t i = 1; i < v.size(); ++i) {
    const Contact c = v[i];
    std::size_t k = i;
    while (k > 0 &&
           (v[k - 1].id_a > c.id_a || (v[k - 1].id_a == c.id_a && v[k - 1].id_b > c.id_b))) {
      v[k] = v[k - 1];
      --k;
    }
    v[k] = c;
  }
}

float max_penetration(const Compound& a, const Pose& pa, const Compound& b, const Pose& pb) {
  float depth = 0;
  if (!overlaps(world_aabb(a, pa), world_aabb(b, pb))) return 0;
  for (const Primitive& x : a)
    for (const Primitive& y : b) {
      if (!overlaps(world_aabb(x, pa), world_aabb(y, pb))) continue;
      query(x, pa, y, pb, true, 0, 1, nullptr, &depth);
    }
  return depth;
}

}  // namespace engine
