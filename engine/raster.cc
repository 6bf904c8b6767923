#include "engine/raster.h"

#include <immintrin.h>

#include <cmath>
#include <cstring>

#include "arena/fixed_vector.h"
#include "engine/detmath.h"

namespace engine {
namespace {

// Side clipping keeps screen coordinates inside a guard band of this many half-widths,
// so fixed-point positions stay below 2^20 and edge products fit in int64.
constexpr float kGuard = 8.0f;
// Sutherland-Hodgman against 5 planes adds at most one vertex per plane.
constexpr int kMaxClipVerts = 3 + 5;

struct Mat3 {
  float m[3][3];
};

Mat3 to_matrix(Quat q) {
  const float w = q.w, x = q.x, y = q.y, z = q.z;
  Mat3 r;
  r.m[0][0] = 1 - 2 * (y * y + z * z), r.m[0][1] = 2 * (x * y - w * z),
  r.m[0][2] = 2 * (x * z + w * y);
  r.m[1][0] = 2 * (x * y + w * z), r.m[1][1] = 1 - 2 * (x * x + z * z),
  r.m[1][2] = 2 * (y * z - w * x);
  r.m[2][0] = 2 * (x * z - w * y), r.m[2][1] = 2 * (y * z + w * x),
  r.m[2][2] = 1 - 2 * (x * x + y * y);
  return r;
}

inline Vec3 apply(const Mat3& a, Vec3 v, Vec3 t) {
  return {a.m[0][0] * v.x + a.m[0][1] * v.y + a.m[0][2] * v.z + t.x,
          a.m[1][0] * v.x + a.m[1][1] * v.y + a.m[1][2] * v.z + t.y,
          a.m[2][0] * v.x + a.m[2][1] * v.y + a.m[2][2] * v.z + t.z};
}

inline std::int32_t to_fixed(float v) {
  return static_cast<std::int32_t>(std::floor(v * float(1 << kSubpixelBits) + 0.5f));
}

// A clip-space vertex: view position plus mesh-local position (for textures).
struct ClipVert {
  Vec3 view;
  Vec3 local;
};

// Signed distance to each clip plane (>= 0 inside): near, and the guard-band sides.
inline float plane_dist(const Raster& r, int plane, Vec3 v) {
  const float gx = kGuard * r.cx / r.focal, gy = kGuard * r.cy / r.focal;
  switch (plane) {
    case 0:
      return v.z - r.camera.near;
    case 1:
      return gx * v.z - v.x;
    case 2:
      return gx * v.z + v.x;
    case 3:
      return gy * v.z - v.y;
    default:
      return gy * v.z + v.y;
  }
}

int clip_polygon(const Raster& r, ClipVert* poly, int n, ClipVert* tmp) {
  for (int plane = 0; plane < 5 && n > 0; ++plane) {
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const ClipVert& a = poly[i];
      const ClipVert& b = poly[(i + 1) % n];
      const float da = plane_dist(r, plane, a.view), db = plane_dist(r, plane, b.view);
      if (da >= 0) tmp[m++] = a;
      if ((da >= 0) != (db >= 0)) {
        const float t = da / (da - db);
        tmp[m++] = {a.view + (b.view - a.view) * t, a.local + (b.local - a.local) * t};
      }
    }
    for (int i = 0; i < m; ++i) poly[i] = tmp[i];
    n = m;
  }
  return n;
}

inline bool texture_bit(const Material& mat, Vec3 p) {
  const float f = mat.frequency;
  const float u = p.x * f, v = p.y * f, w = p.z * f;
  const float fu = std::floor(u), fv = std::floor(v), fw = std::floor(w);
  switch (mat.texture) {
    case Texture::kStripes:
      return (static_cast<std::int64_t>(fv) & 1) != 0;
    case Texture::kChecker:
      return ((static_cast<std::int64_t>(fu) + static_cast<std::int64_t>(fv) +
               static_cast<std::int64_t>(fw)) &
              1) != 0;
    case Texture::kSpots: {
      // one spot in a pseudo-random third of the lattice cells
      const std::uint32_t h =
          static_cast<std::uint32_t>(static_cast<std::int64_t>(fu)) * 73856093u ^
          static_cast<std::uint32_t>(static_cast<std::int64_t>(fv)) * 19349663u ^
          static_cast<std::uint32_t>(static_cast<std::int64_t>(fw)) * 83492791u;
      if ((h >> 7) % 3 != 0) return false;
      const float du = u - fu - 0.5f, dv = v - fv - 0.5f, dw = w - fw - 0.5f;
      return du * du + dv * dv + dw * dw < 0.16f;
    }
    default:
      return false;
  }
}

// Linear function of the pixel centre: q(x, y) = a*(x + 0.5) + b*(y + 0.5) + c.
struct Plane {
  double a, b, c;
};

Plane make_plane(const double sx[3], const double sy[3], const double q[3]) {
  const double ux = sx[1] - sx[0], uy = sy[1] - sy[0], vx = sx[2] - sx[0], vy = sy[2] - sy[0];
  const double det = ux * vy - vx * uy;
  const double dq1 = q[1] - q[0], dq2 = q[2] - q[0];
  Plane p;
  p.a = (dq1 * vy - dq2 * uy) / det;
  p.b = (ux * dq2 - vx * dq1) / det;
  p.c = q[0] - p.a * sx[0] - p.b * sy[0];
  return p;
}

// Shaded colour of one material under a light factor, and its gray.
void shade(const Material& mat, float s, std::uint8_t rgb[2][3], std::uint8_t gray[2]) {
  if (mat.emissive) s = 1.0f;
  for (int t = 0; t < 2; ++t) {
    const std::uint8_t* c = t == 0 ? mat.color : mat.color2;
    for (int k = 0; k < 3; ++k) {
      const float v = c[k] * s + 0.5f;
      rgb[t][k] = v >= 255.0f ? 255 : static_cast<std::uint8_t>(v);
    }
    gray[t] = luma_bt601(rgb[t][0], rgb[t][1], rgb[t][2]);
  }
}

// Rasterizes one clipped triangle (view-space verts, all with z >= near).
void draw_triangle(Raster& r, const std::int32_t fx[3], const std::int32_t fy[3],
                   const float inv_z[3], const Vec3* local, const Material& mat,
                   std::uint16_t slot) {
  const double one = 1.0 / double(1 << kSubpixelBits);
  const double sx[3] = {fx[0] * one, fx[1] * one, fx[2] * one};
  const double sy[3] = {fy[0] * one, fy[1] * one, fy[2] * one};
  const double qz[3] = {inv_z[0], inv_z[1], inv_z[2]};
  const Plane pz = make_plane(sx, sy, qz);
  const float za = static_cast<float>(pz.a);
  const float zb = static_cast<float>(pz.b);
  const float zc = static_cast<float>(pz.c + 0.5 * pz.a + 0.5 * pz.b);
  const int w = r.width;
  float* const depth = r.inv_depth;
  std::uint16_t* const tag = r.tag;
  std::uint8_t* const gray = r.gray;
  const std::uint16_t t0 = static_cast<std::uint16_t>(slot << 1);
  if (mat.texture == Texture::kNone) {
    const std::uint8_t g0 = r.tag_gray[t0];
    raster_spans(fx, fy, r.width, r.height, [&](int y, int x0, int x1) {
      float* drow = depth + y * w;
      std::uint16_t* trow = tag + y * w;
      std::uint8_t* grow = gray + y * w;
      const float base = zc + zb * static_cast<float>(y);
      // 8 pixels per step with AVX2 (x86-64-v3 is the fixed ISA), the last step masked to
      // the span: every pixel gets the same mul-then-add whatever the span's alignment.
      // The lanes past x1 rewrite the values they read (the buffers have kFramePad spare
      // elements at the end, so the last row's step stays inside them).
      const __m256 vza = _mm256_set1_ps(za), vbase = _mm256_set1_ps(base);
      const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
      const __m128i vt = _mm_set1_epi16(static_cast<short>(t0));
      const __m128i vg = _mm_set1_epi8(static_cast<char>(g0));
      for (int x = x0; x <= x1; x += 8) {
        const __m256i lanes = _mm256_add_epi32(_mm256_set1_epi32(x), iota);
        const __m256 z = _mm256_add_ps(vbase, _mm256_mul_ps(vza, _mm256_cvtepi32_ps(lanes)));
        const __m256 d = _mm256_loadu_ps(drow + x);
        const __m256 in_span =
            _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(x1 + 1), lanes));
        const __m256 m = _mm256_and_ps(_mm256_cmp_ps(z, d, _CMP_GT_OQ), in_span);
        _mm256_storeu_ps(drow + x, _mm256_blendv_ps(d, z, m));
        const __m256i mi = _mm256_castps_si256(m);
        const __m128i m16 =
            _mm_packs_epi32(_mm256_castsi256_si128(mi), _mm256_extracti128_si256(mi, 1));
        __m128i* tp = reinterpret_cast<__m128i*>(trow + x);
        _mm_storeu_si128(tp, _mm_blendv_epi8(_mm_loadu_si128(tp), vt, m16));
        const __m128i m8 = _mm_packs_epi16(m16, m16);
        __m128i* gp = reinterpret_cast<__m128i*>(grow + x);
        _mm_storel_epi64(gp, _mm_blendv_epi8(_mm_loadl_epi64(gp), vg, m8));
      }
    });
    return;
  }
  // textured: perspective-correct local position = (local/z interpolated) / (1/z)
  Plane pl[3];
  for (int k = 0; k < 3; ++k) {
    double q[3];
    for (int i = 0; i < 3; ++i) {
      const Vec3 l = local[i];
      q[i] = (k == 0 ? l.x : k == 1 ? l.y : l.z) * double(inv_z[i]);
    }
    pl[k] = make_plane(sx, sy, q);
  }
  raster_spans(fx, fy, r.width, r.height, [&](int y, int x0, int x1) {
    float* drow = depth + y * w;
    std::uint16_t* trow = tag + y * w;
    const float base = zc + zb * static_cast<float>(y);
    for (int x = x0; x <= x1; ++x) {
      const float z = base + za * static_cast<float>(x);
      if (z > drow[x]) {
        drow[x] = z;
        const double px = x + 0.5, py = y + 0.5;
        const double iz = pz.a * px + pz.b * py + pz.c;
        const double s = iz > 0 ? 1.0 / iz : 0.0;
        const Vec3 p{static_cast<float>((pl[0].a * px + pl[0].b * py + pl[0].c) * s),
                     static_cast<float>((pl[1].a * px + pl[1].b * py + pl[1].c) * s),
                     static_cast<float>((pl[2].a * px + pl[2].b * py + pl[2].c) * s)};
        const std::uint16_t t = static_cast<std::uint16_t>(t0 | (texture_bit(mat, p) ? 1 : 0));
        trow[x] = t;
        gray[y * w + x] = r.tag_gray[t];
      }
    }
  });
}

}  // namespace

Camera camera_from_pose(const Pose& p) {
  Camera c;
  c.eye = p.p;
  c.right = rotate(p.q, {1, 0, 0});
  c.up = rotate(p.q, {0, 1, 0});
  c.forward = rotate(p.q, {0, 0, 1});
  return c;
}

void mesh_finish(Mesh& mesh, Vec3* normals_out) {
  Vec3 lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
  for (std::uint32_t i = 0; i < mesh.num_vertices; ++i) {
    const Vec3 v = mesh.vertices[i];
    lo = {v.x < lo.x ? v.x : lo.x, v.y < lo.y ? v.y : lo.y, v.z < lo.z ? v.z : lo.z};
    hi = {v.x > hi.x ? v.x : hi.x, v.y > hi.y ? v.y : hi.y, v.z > hi.z ? v.z : hi.z};
  }
  mesh.center = mesh.num_vertices ? (lo + hi) * 0.5f : Vec3{0, 0, 0};
  float r2 = 0;
  for (std::uint32_t i = 0; i < mesh.num_vertices; ++i) {
    const Vec3 d = mesh.vertices[i] - mesh.center;
    if (dot(d, d) > r2) r2 = dot(d, d);
  }
  mesh.radius = std::sqrt(r2);
  for (std::uint32_t t = 0; t < mesh.num_triangles; ++t) {
    const MeshTriangle& tri = mesh.triangles[t];
    const Vec3 a = mesh.vertices[tri.v[0]], b = mesh.vertices[tri.v[1]],
               c = mesh.vertices[tri.v[2]];
    normals_out[t] = normalize(cross(b - a, c - a));
  }
  mesh.normals = normals_out;
}

std::size_t raster_bytes(int width, int height) {
  const std::size_t px = static_cast<std::size_t>(width) * height + kFramePad;
  auto up = [](std::size_t b) { return (b + arena::kAlign - 1) / arena::kAlign * arena::kAlign; };
  return up(px * sizeof(float)) + up(px * sizeof(std::uint16_t)) + up(px) +
         up(std::size_t{2} * (kMaxFrameTriangles + 1) * 3) +
         up(std::size_t{2} * (kMaxFrameTriangles + 1)) +
         up(std::size_t{kMaxFrameTriangles + 1} * sizeof(std::uint16_t)) +
         up(std::size_t{kMaxMeshVertices} * sizeof(Vec3)) +
         up(std::size_t{kMaxMeshVertices} * 2 * sizeof(std::int32_t));
}

void raster_init(Raster& r, arena::Arena& mem, int width, int height) {
  if (width <= 0 || height <= 0 || width > 4096 || height > 4096)
    throw arena::CapacityError("raster_init: frame size must be within 1..4096 pixels");
  r.width = width;
  r.height = height;
  const std::size_t px = static_cast<std::size_t>(width) * height + kFramePad;
  r.inv_depth = LK_ALLOC_ZEROED(mem, float, px);
  r.tag = LK_ALLOC_ZEROED(mem, std::uint16_t, px);
  r.gray = LK_ALLOC_ZEROED(mem, std::uint8_t, px);
  r.tag_rgb = reinterpret_cast<std::uint8_t(*)[3]>(
      LK_ALLOC_ZEROED(mem, std::uint8_t, 2 * (kMaxFrameTriangles + 1) * 3));
  r.tag_gray = LK_ALLOC_ZEROED(mem, std::uint8_t, 2 * (kMaxFrameTriangles + 1));
  r.slot_instance = LK_ALLOC_ZEROED(mem, std::uint16_t, kMaxFrameTriangles + 1);
  r.view = LK_ALLOC(mem, Vec3, kMaxMeshVertices);
  r.screen =
      reinterpret_cast<std::int32_t(*)[2]>(LK_ALLOC(mem, std::int32_t, 2 * kMaxMeshVertices));
}

void raster_begin(Raster& r, const Camera& camera) {
  const std::size_t px = static_cast<std::size_t>(r.width) * r.height;
  std::memset(r.inv_depth, 0, px * sizeof(float));
  std::memset(r.tag, 0, px * sizeof(std::uint16_t));
  std::memset(r.gray, luma_bt601(r.background[0], r.background[1], r.background[2]), px);
  r.camera = camera;
  r.cx = 0.5f * r.width;
  r.cy = 0.5f * r.height;
  double s, c;
  detmath::sincos(0.5 * camera.fov_x, &s, &c);
  r.focal = static_cast<float>(r.cx * c / s);
  r.front_positive = dot(cross(camera.right, camera.up), camera.forward) > 0;
  for (int t = 0; t < 2; ++t) {
    for (int k = 0; k < 3; ++k) r.tag_rgb[t][k] = r.background[k];
    r.tag_gray[t] = luma_bt601(r.background[0], r.background[1], r.background[2]);
  }
  r.slot_instance[0] = 0;
  r.slots_used = 1;
  r.stats = RasterStats{};
}

void raster_draw(Raster& r, const DrawItem& item) {
  const Mesh& mesh = *item.mesh;
  ++r.stats.draws;
  if (mesh.num_vertices > static_cast<std::uint32_t>(kMaxMeshVertices))
    arena::throw_capacity("raster_draw: kMaxMeshVertices", kMaxMeshVertices);
  // mesh local -> view: inverse(camera) * pose
  const Camera& cam = r.camera;
  const Mat3 pr = to_matrix(item.pose.q);
  Mat3 rot;  // rows: right, up, forward applied after the pose rotation
  const Vec3 basis[3] = {cam.right, cam.up, cam.forward};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      rot.m[i][j] = basis[i].x * pr.m[0][j] + basis[i].y * pr.m[1][j] + basis[i].z * pr.m[2][j];
  const Vec3 rel = item.pose.p - cam.eye;
  const Pose to_view{{dot(basis[0], rel), dot(basis[1], rel), dot(basis[2], rel)}, quat_identity()};
  // whole-draw culling: bounding sphere against near and the four frustum sides
  {
    const Vec3 c = apply(rot, mesh.center, to_view.p);
    const float rad = mesh.radius;
    const float hx = r.cx / r.focal, hy = r.cy / r.focal;  // tan of half angles
    const float nx = 1.0f / std::sqrt(1 + hx * hx), ny = 1.0f / std::sqrt(1 + hy * hy);
    if (c.z + rad < r.camera.near || (hx * c.z - c.x) * nx < -rad || (hx * c.z + c.x) * nx < -rad ||
        (hy * c.z - c.y) * ny < -rad || (hy * c.z + c.y) * ny < -rad) {
      ++r.stats.draws_culled;
      return;
    }
  }
  // light in mesh-local coordinates: one rotation per draw instead of one per triangle
  const Vec3 light_local = rotate(conjugate(item.pose.q), normalize(r.light.direction));
  const float gx = kGuard * r.cx / r.focal, gy = kGuard * r.cy / r.focal;
  const std::int64_t sgn = r.front_positive ? -1 : 1;  // makes front faces negative
  for (std::uint32_t i = 0; i < mesh.num_vertices; ++i) {
    const Vec3 v = apply(rot, mesh.vertices[i], to_view.p);
    r.view[i] = v;
    if (v.z >= r.camera.near && v.x <= gx * v.z && -v.x <= gx * v.z && v.y <= gy * v.z &&
        -v.y <= gy * v.z) {
      const float inv = 1.0f / v.z;
      r.screen[i][0] = to_fixed(r.cx + r.focal * v.x * inv);
      r.screen[i][1] = to_fixed(r.cy - r.focal * v.y * inv);
    } else {
      r.screen[i][0] = INT32_MIN;  // marks "needs clipping"
    }
  }
  for (std::uint32_t t = 0; t < mesh.num_triangles; ++t) {
    const MeshTriangle& tri = mesh.triangles[t];
    ++r.stats.triangles;
    const Material& mat = item.palette[tri.material];
    const std::uint32_t i0 = tri.v[0], i1 = tri.v[1], i2 = tri.v[2];
    ClipVert poly[kMaxClipVerts], tmp[kMaxClipVerts];
    int n = 3;
    const bool inside = r.screen[i0][0] != INT32_MIN && r.screen[i1][0] != INT32_MIN &&
                        r.screen[i2][0] != INT32_MIN;
    std::int32_t fx[kMaxClipVerts], fy[kMaxClipVerts];
    float iz[kMaxClipVerts];
    Vec3 loc[kMaxClipVerts];
    const std::uint32_t idx[3] = {i0, i1, i2};
    if (inside) {
      for (int k = 0; k < 3; ++k) {
        fx[k] = r.screen[idx[k]][0];
        fy[k] = r.screen[idx[k]][1];
        iz[k] = 1.0f / r.view[idx[k]].z;
        loc[k] = mesh.vertices[idx[k]];
      }
    } else {
      // trivially outside one plane: skip; else clip the polygon
      bool out = false;
      for (int plane = 0; plane < 5 && !out; ++plane)
        out = plane_dist(r, plane, r.view[i0]) < 0 && plane_dist(r, plane, r.view[i1]) < 0 &&
              plane_dist(r, plane, r.view[i2]) < 0;
      if (out) continue;
      ++r.stats.triangles_clipped;
      for (int k = 0; k < 3; ++k) poly[k] = {r.view[idx[k]], mesh.vertices[idx[k]]};
      n = clip_polygon(r, poly, 3, tmp);
      if (n < 3) continue;
      for (int k = 0; k < n; ++k) {
        const Vec3 v = poly[k].view;
        const float inv = 1.0f / v.z;
        fx[k] = to_fixed(r.cx + r.focal * v.x * inv);
        fy[k] = to_fixed(r.cy - r.focal * v.y * inv);
        iz[k] = inv;
        loc[k] = poly[k].local;
      }
    }
    // back-face culling on the exact fixed-point winding (front faces are counter-clockwise
    // from outside; their projected sign depends on the camera basis handedness)
    const std::int64_t area2 = sgn * (std::int64_t(fx[1] - fx[0]) * (fy[2] - fy[0]) -
                                      std::int64_t(fy[1] - fy[0]) * (fx[2] - fx[0]));
    if (area2 >= 0 && n == 3) continue;
    // one slot per source triangle: its shade and instance
    if (r.slots_used > kMaxFrameTriangles)
      arena::throw_capacity("raster_draw: kMaxFrameTriangles", kMaxFrameTriangles);
    const std::uint16_t slot = static_cast<std::uint16_t>(r.slots_used++);
    const float ndl = -dot(mesh.normals[t], light_local);
    const float s = r.light.ambient + r.light.diffuse * (ndl > 0 ? ndl : 0.0f);
    std::uint8_t rgb[2][3], gray[2];
    shade(mat, s, rgb, gray);
    for (int k = 0; k < 3; ++k) {
      r.tag_rgb[2 * slot][k] = rgb[0][k];
      r.tag_rgb[2 * slot + 1][k] = rgb[1][k];
    }
    r.tag_gray[2 * slot] = gray[0];
    r.tag_gray[2 * slot + 1] = gray[1];
    r.slot_instance[slot] = item.instance;
    ++r.stats.triangles_drawn;
    // fan over the clipped polygon
    for (int k = 1; k + 1 < n; ++k) {
      const std::int32_t tx[3] = {fx[0], fx[k], fx[k + 1]};
      const std::int32_t ty[3] = {fy[0], fy[k], fy[k + 1]};
      const std::int64_t a2 = sgn * (std::int64_t(tx[1] - tx[0]) * (ty[2] - ty[0]) -
                                     std::int64_t(ty[1] - ty[0]) * (tx[2] - tx[0]));
      if (a2 >= 0) continue;  // back-facing or degenerate piece
      const float tz[3] = {iz[0], iz[k], iz[k + 1]};
      const Vec3 tl[3] = {loc[0], loc[k], loc[k + 1]};
      draw_triangle(r, tx, ty, tz, tl, mat, slot);
    }
  }
}

void raster_resolve(const Raster& r, std::uint8_t* rgb, std::uint8_t* gray, std::uint16_t* ids) {
  const std::size_t px = static_cast<std::size_t>(r.width) * r.height;
  const std::uint16_t* tag = r.tag;
  // gray is written while rasterizing; copy it out unless the caller reads r.gray itself
  if (gray && gray != r.gray) std::memcpy(gray, r.gray, px);
  if (ids)
    for (std::size_t i = 0; i < px; ++i) ids[i] = r.slot_instance[tag[i] >> 1];
  if (rgb)
    for (std::size_t i = 0; i < px; ++i) {
      const std::uint8_t* c = r.tag_rgb[tag[i]];
      rgb[3 * i] = c[0];
      rgb[3 * i + 1] = c[1];
      rgb[3 * i + 2] = c[2];
    }
}

}  // namespace engine
