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
  // runs of one instance per row: one table lookup and one bounds update per run. A run
  // is the tags in the instance's slot range (both texture bits), tested sixteen at a time
  // as (tag - first) <= last - first, unsigned.
  const std::uint16_t* inst = r.raster.slot_instance;
  for (int y = 0; y < kImageSize; ++y) {
    const std::uint16_t* row = r.raster.tag + y * kImageSize;
    std::uint16_t* out = r.ids + y * kImageSize;
    int x = 0;
    while (x < kImageSize) {
      const std::uint16_t v = inst[row[x] >> 1];
      const std::uint16_t first = static_cast<std::uint16_t>(2 * r.slot_begin[v]);
      const std::uint16_t width = static_cast<std::uint16_t>(2 * r.slot_begin[v + 1] - 1 - first);
      const __m256i vfirst = _mm256_set1_epi16(static_cast<short>(first));
      const __m256i vwidth = _mm256_set1_epi16(static_cast<short>(width));
      int e = x + 1;
      // past the row's end the loads read the next row or the tag buffer's spare elements
      // (engine::kFramePad); the run is cut at the row's end below
      for (;;) {
        const __m256i q =
            _mm256_sub_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + e)), vfirst);
        const __m256i in = _mm256_cmpeq_epi16(_mm256_min_epu16(q, vwidth), q);
        const unsigned out_of_run = ~static_cast<unsigned>(_mm256_movemask_epi8(in));
        if (out_of_run != 0) {
          e += __builtin_ctz(out_of_run) / 2;
          break;
        }
        e += 16;
        if (e >= kImageSize) break;
      }
      if (e > kImageSize) e = kImageSize;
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
  r.slot_begin[0] = 0;  // the background's slot
  for (int id = 0; id < m.num_objects; ++id) {
    r.slot_begin[id + 1] = static_cast<std::uint16_t>(r.raster.slots_used);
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
  r.slot_begin[m.num_objects + 1] = static_cast<std::uint16_t>(r.raster.slots_used);
}

}  // namespace kitchen
