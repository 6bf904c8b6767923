#include "kitchen/render.h"

#include <immintrin.h>

#include <cstring>

#include "engine/detmath.h"
#include "kitchen/appearance.h"
#include "kitchen/step.h"
#include "kitchen/visibility.h"

namespace kitchen {
namespace {

engine::Camera to_engine_camera(const Camera& c) {
  engine::Camera e;
  e.eye = c.eye;
  e.right = c.right;
  e.up = c.up;
  e.forward = c.forward;
  e.fov_x = c.fov_y;  // square image: horizontal = vertical
  e.near = 0.05f;
  return e;
}

// The held object at the root of id's carry chain (kNone when id is not carried).
int carried_root(const Data& d, int id) {
  if (d.held[id]) return id;
  int p = d.parent[id];
  for (int k = 0; k < kMaxObjects && p != kNone; ++k) {
    if (d.held[p]) return p;
    p = d.parent[p];
  }
  return kNone;
}

}  // namespace

void renderer_init(Renderer& r, const Model& m) {
  const std::size_t bytes = kMeshArenaBytes + engine::raster_bytes(kImageSize, kImageSize) +
                            std::size_t{3} * kImageSize * kImageSize + (64u << 10);
  r.mem.init(bytes, "kitchen-renderer");
  r.model = &m;
  build_meshes(m, r.mem, r.meshes);
  engine::raster_init(r.raster, r.mem, kImageSize, kImageSize);
  // what shows above the 2.5 m walls: a pale ceiling colour rather than a black void
  r.raster.background[0] = 190, r.raster.background[1] = 192, r.raster.background[2] = 198;
  r.gray = r.raster.gray;
  r.ids = LK_ALLOC(r.mem, std::uint16_t, kImageSize * kImageSize);
}

engine::Pose draw_pose(const Model& m, const Data& d, int id) {
  const int root = carried_root(d, id);
  if (root == kNone) return d.pose[id];
  const Camera c = camera(m, d);
  // the held object's centre at the hand; its contents keep their offset from it
  const engine::Vec3 hand =
      c.eye + c.right * kHandOffset.x + c.up * kHandOffset.y + c.forward * kHandOffset.z;
  const engine::Vec3 off = d.pose[id].p - d.pose[root].p;
  return {hand + off, d.pose[id].q};
}

void render(const Model& m, const Data& d, Renderer& r, std::uint8_t* rgb) {
  render_raster(m, d, r);
  render_resolve(r, rgb);
}

void render_resolve(Renderer& r, std::uint8_t* rgb, InstanceStats* st, bool write_ids) {
  if (rgb) engine::raster_resolve(r.raster, rgb, nullptr, nullptr);
  if (st) {
    for (int i = 0; i <= kMaxObjects; ++i) {
      st->count[i] = 0;
      st->x0[i] = st->y0[i] = kImageSize;
      st->x1[i] = st->y1[i] = 0;
    }
  }
  // runs of equal tags per row: one table lookup and one bounds update per run
  const std::uint16_t* inst = r.raster.slot_instance;
  const __m256i tex_mask = _mm256_set1_epi16(static_cast<short>(0xFFFE));
  for (int y = 0; y < kImageSize; ++y) {
    const std::uint16_t* row = r.raster.tag + y * kImageSize;
    std::uint16_t* out = r.ids + y * kImageSize;
    int x = 0;
    while (x < kImageSize) {
      const std::uint16_t t = row[x] & 0xFFFE;  // texture bit does not change the instance
      int e = x + 1;
      // sixteen tags per AVX2 compare (texture bits masked off), then the tail one by one
      const __m256i vt = _mm256_set1_epi16(static_cast<short>(t));
      while (e + 16 <= kImageSize) {
        const __m256i q = _mm256_and_si256(
            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + e)), tex_mask);
        const unsigned ne = ~static_cast<unsigned>(_mm256_movemask_epi8(_mm256_cmpeq_epi16(q, vt)));
        if (ne != 0) {
          e += __builtin_ctz(ne) / 2;
          break;
        }
        e += 16;
      }
      while (e < kImageSize && (row[e] & 0xFFFE) == t) ++e;
      const std::uint16_t v = inst[t >> 1];
      if (write_ids)
        for (int k = x; k < e; ++k) out[k] = v;
      if (st && v != 0 && v <= kMaxObjects) {
        st->count[v] += static_cast<std::uint32_t>(e - x);
        if (x < st->x0[v]) st->x0[v] = static_cast<std::int16_t>(x);
        if (e > st->x1[v]) st->x1[v] = static_cast<std::int16_t>(e);
        if (y < st->y0[v]) st->y0[v] = static_cast<std::int16_t>(y);
        if (y + 1 > st->y1[v]) st->y1[v] = static_cast<std::int16_t>(y + 1);
      }
      x = e;
    }
  }
}

void render_raster(const Model& m, const Data& d, Renderer& r) {
  engine::raster_begin(r.raster, to_engine_camera(camera(m, d)));
  for (int id = 0; id < m.num_objects; ++id) {
    if (!d.active[id]) continue;
    const ObjectMeshes& om = r.meshes.obj[id];
    engine::Material* pal = r.palette[id];
    object_palette(m, d, id, pal);
    const engine::Pose pose = draw_pose(m, d, id);
    const std::uint16_t inst = static_cast<std::uint16_t>(id + 1);
    auto draw = [&](const engine::Mesh& mesh, const engine::Pose& p) {
      if (mesh.num_triangles > 0) engine::raster_draw(r.raster, {&mesh, p, pal, inst});
    };
    const engine::Mesh* body = &om.part[kPartBody];
    if (d.sliced[id] && om.part[kPartSliced].num_triangles > 0) body = &om.part[kPartSliced];
    if (d.broken[id] && om.part[kPartBroken].num_triangles > 0) body = &om.part[kPartBroken];
    draw(*body, pose);
    draw(d.toggled[id] ? om.part[kPartOn] : om.part[kPartOff], pose);
    if (d.filled[id]) draw(om.part[kPartFilled], pose);
    if (om.part[kPartDoor].num_triangles > 0) {
      float f = d.open_fraction[id];
      if (f <= 0 && d.open[id]) f = 1;
      // hinge frame, then swing outwards: yaw(-angle) turns the door's +x towards +z
      const engine::Pose hinge = engine::compose(pose, om.hinge);
      const engine::Pose door{hinge.p,
                              hinge.q * engine::quat_from_yaw(-0.5 * engine::detmath::kPi * f)};
      draw(om.part[kPartDoor], door);
    }
  }
}

}  // namespace kitchen
