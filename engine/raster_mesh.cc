#include "engine/raster_mesh.h"

#include "engine/detmath.h"

namespace engine {

MeshBuilder::MeshBuilder(arena::Arena& scratch, int max_vertices, int max_triangles)
    : max_v_(max_vertices), max_t_(max_triangles) {
  if (max_vertices > 65535) arena::throw_capacity("MeshBuilder: 16-bit vertex index", 65535);
  v_ = LK_ALLOC(scratch, Vec3, max_vertices);
  t_ = LK_ALLOC(scratch, MeshTriangle, max_triangles);
}

std::uint16_t MeshBuilder::vertex(Vec3 p) {
  if (nv_ >= max_v_) arena::throw_capacity("MeshBuilder vertices", max_v_);
  v_[nv_] = transform(xf_, p);
  return static_cast<std::uint16_t>(nv_++);
}

void MeshBuilder::tri(std::uint16_t a, std::uint16_t b, std::uint16_t c, std::uint16_t m) {
  if (nt_ >= max_t_) arena::throw_capacity("MeshBuilder triangles", max_t_);
  t_[nt_++] = {{a, b, c}, m};
}

void MeshBuilder::quad(Vec3 a, Vec3 b, Vec3 c, Vec3 d, std::uint16_t m) {
  const std::uint16_t ia = vertex(a), ib = vertex(b), ic = vertex(c), id = vertex(d);
  tri(ia, ib, ic, m);
  tri(ia, ic, id, m);
}

void MeshBuilder::box(Vec3 c, Vec3 h, std::uint16_t m, bool inward) {
  const Vec3 p[8] = {{c.x - h.x, c.y - h.y, c.z - h.z}, {c.x + h.x, c.y - h.y, c.z - h.z},
                     {c.x + h.x, c.y + h.y, c.z - h.z}, {c.x - h.x, c.y + h.y, c.z - h.z},
                     {c.x - h.x, c.y - h.y, c.z + h.z}, {c.x + h.x, c.y - h.y, c.z + h.z},
                     {c.x + h.x, c.y + h.y, c.z + h.z}, {c.x - h.x, c.y + h.y, c.z + h.z}};
  // faces counter-clockwise seen from outside
  static const int kFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 4, 7, 3},
                                   {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}};
  for (const auto& f : kFaces) {
    if (inward)
      quad(p[f[3]], p[f[2]], p[f[1]], p[f[0]], m);
    else
      quad(p[f[0]], p[f[1]], p[f[2]], p[f[3]], m);
  }
}

template <typename Side>
void MeshBuilder::ring(Vec3 c, float r0, float r1, float hh, int seg, Side&& side) {
  if (seg < 3) seg = 3;
  RingSide s{};
  s.bottom_centre = vertex({c.x, c.y - hh, c.z});
  s.top_centre = vertex({c.x, c.y + hh, c.z});
  std::uint16_t first_b = 0, first_t = 0;
  for (int i = 0; i <= seg; ++i) {
    if (i == seg) {
      s.bottom = first_b, s.top = first_t;
    } else {
      double sn, co;
      detmath::sincos(detmath::kTwoPi * i / seg, &sn, &co);
      const float sx = static_cast<float>(co), sz = static_cast<float>(sn);
      s.bottom = vertex({c.x + r0 * sx, c.y - hh, c.z + r0 * sz});
      s.top = vertex({c.x + r1 * sx, c.y + hh, c.z + r1 * sz});
    }
    if (i == 0)
      first_b = s.bottom, first_t = s.top;
    else
      side(s);
    s.prev_bottom = s.bottom, s.prev_top = s.top;
  }
}

void MeshBuilder::frustum(Vec3 c, float r0, float r1, float hh, int seg, std::uint16_t m,
                          std::uint16_t cap) {
  ring(c, r0, r1, hh, seg, [&](const RingSide& s) {
    // angle grows from +x towards +z: seen from outside that is clockwise, so flip
    tri(s.prev_bottom, s.top, s.bottom, m);
    if (r1 > 0) tri(s.prev_bottom, s.prev_top, s.top, m);
    tri(s.bottom_centre, s.prev_bottom, s.bottom, cap);
    if (r1 > 0) tri(s.top_centre, s.top, s.prev_top, cap);
  });
}

void MeshBuilder::cylinder(Vec3 c, float r, float hh, int seg, std::uint16_t m, bool open_top) {
  ring(c, r, r, hh, seg, [&](const RingSide& s) {
    tri(s.prev_bottom, s.top, s.bottom, m);
    tri(s.prev_bottom, s.prev_top, s.top, m);
    tri(s.bottom_centre, s.prev_bottom, s.bottom, m);
    if (open_top) {
      // inner wall, so an open vessel shows its inside
      tri(s.prev_bottom, s.bottom, s.top, m);
      tri(s.prev_bottom, s.top, s.prev_top, m);
    } else {
      tri(s.top_centre, s.top, s.prev_top, m);
    }
  });
}

void MeshBuilder::ellipsoid(Vec3 c, Vec3 rad, int rings, int seg, std::uint16_t m) {
  if (rings < 2) rings = 2;
  if (seg < 3) seg = 3;
  const int base = nv_;
  // vertex grid: ring 0 = bottom pole .. ring `rings` = top pole, each with `seg` columns
  for (int i = 0; i <= rings; ++i) {
    double sp, cp;
    detmath::sincos(detmath::kPi * i / rings - detmath::kHalfPi, &sp, &cp);
    for (int j = 0; j < seg; ++j) {
      double s, co;
      detmath::sincos(detmath::kTwoPi * j / seg, &s, &co);
      vertex({c.x + rad.x * static_cast<float>(cp * co), c.y + rad.y * static_cast<float>(sp),
              c.z + rad.z * static_cast<float>(cp * s)});
    }
  }
  auto at = [&](int i, int j) { return static_cast<std::uint16_t>(base + i * seg + (j % seg)); };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < seg; ++j) {
      if (i > 0) tri(at(i, j), at(i + 1, j + 1), at(i, j + 1), m);
      if (i + 1 < rings) tri(at(i, j), at(i + 1, j), at(i + 1, j + 1), m);
    }
}

Mesh MeshBuilder::finish(arena::Arena& out) {
  Mesh mesh;
  Vec3* v = LK_ALLOC(out, Vec3, nv_ > 0 ? nv_ : 1);
  MeshTriangle* t = LK_ALLOC(out, MeshTriangle, nt_ > 0 ? nt_ : 1);
  Vec3* n = LK_ALLOC(out, Vec3, nt_ > 0 ? nt_ : 1);
  for (int i = 0; i < nv_; ++i) v[i] = v_[i];
  for (int i = 0; i < nt_; ++i) t[i] = t_[i];
  mesh.vertices = v;
  mesh.triangles = t;
  mesh.num_vertices = static_cast<std::uint32_t>(nv_);
  mesh.num_triangles = static_cast<std::uint32_t>(nt_);
  mesh_finish(mesh, n);
  nv_ = nt_ = 0;
  xf_ = pose_identity();
  return mesh;
}

}  // namespace engine
