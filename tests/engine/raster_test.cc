#include "engine/raster.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <vector>

#include "arena/alloc_counter.h"
#include "engine/hash.h"
#include "engine/raster_mesh.h"
#include "engine/rng.h"

namespace {

constexpr int kW = 300, kH = 300;

// Reference coverage: the per-pixel top-left test, written independently of the span solver.
bool covers(const std::int32_t* xs, const std::int32_t* ys, int px, int py) {
  std::int64_t x[3] = {xs[0], xs[1], xs[2]}, y[3] = {ys[0], ys[1], ys[2]};
  std::int64_t area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
  if (area == 0) return false;
  if (area < 0) std::swap(x[1], x[2]), std::swap(y[1], y[2]);
  const std::int64_t cx = px * 256 + 128, cy = py * 256 + 128;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const std::int64_t dx = x[j] - x[i], dy = y[j] - y[i];
    const std::int64_t e = dx * (cy - y[i]) - dy * (cx - x[i]);
    const bool top_left = dy < 0 || (dy == 0 && dx > 0);
    if (e < 0 || (e == 0 && !top_left)) return false;
  }
  return true;
}

void count_spans(const std::int32_t* xs, const std::int32_t* ys, int w, int h,
                 std::vector<int>& count) {
  engine::raster_spans(xs, ys, w, h, [&](int y, int x0, int x1) {
    for (int x = x0; x <= x1; ++x) ++count[y * w + x];
  });
}

TEST(RasterSpans, MatchPerPixelTopLeftTest) {
  engine::Rng rng = engine::Rng::from_seed(7);
  const int w = 64, h = 48;
  for (int trial = 0; trial < 300; ++trial) {
    std::int32_t xs[3], ys[3];
    for (int k = 0; k < 3; ++k) {
      // snap some vertices to pixel centres/edges to exercise exact ties
      const bool snap = rng.below(2) == 0;
      xs[k] = static_cast<std::int32_t>(rng.below(96 * 256)) - 16 * 256;
      ys[k] = static_cast<std::int32_t>(rng.below(72 * 256)) - 12 * 256;
      if (snap) xs[k] = xs[k] / 128 * 128, ys[k] = ys[k] / 128 * 128;
    }
    std::vector<int> count(w * h, 0);
    count_spans(xs, ys, w, h, count);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        ASSERT_EQ(count[y * w + x], covers(xs, ys, x, y) ? 1 : 0)
            << "trial " << trial << " pixel " << x << "," << y;
  }
}

TEST(RasterSpans, SharedEdgeCoversEveryPixelExactlyOnce) {
  engine::Rng rng = engine::Rng::from_seed(11);
  const int w = 80, h = 80;
  for (int trial = 0; trial < 200; ++trial) {
    // a fan of 6 triangles around a centre: the hexagon-ish polygon is tiled exactly once
    const std::int32_t cx = 40 * 256 + static_cast<std::int32_t>(rng.below(512)) - 256;
    const std::int32_t cy = 40 * 256 + static_cast<std::int32_t>(rng.below(512)) - 256;
    std::int32_t px[6], py[6];
    const std::int32_t ring[6][2] = {{30, 0}, {15, 26}, {-15, 26}, {-30, 0}, {-15, -26}, {15, -26}};
    for (int k = 0; k < 6; ++k) {
      px[k] = cx + ring[k][0] * 256 + static_cast<std::int32_t>(rng.below(256));
      py[k] = cy + ring[k][1] * 256 + static_cast<std::int32_t>(rng.below(256));
      if (trial % 2) px[k] = px[k] / 256 * 256 + 128, py[k] = py[k] / 256 * 256 + 128;
    }
    std::vector<int> count(w * h, 0);
    for (int k = 0; k < 6; ++k) {
      const std::int32_t xs[3] = {cx, px[k], px[(k + 1) % 6]};
      const std::int32_t ys[3] = {cy, py[k], py[(k + 1) % 6]};
      count_spans(xs, ys, w, h, count);
    }
    int inside = 0;
    for (int v : count) {
      ASSERT_LE(v, 1) << "trial " << trial;
      inside += v;
    }
    // no holes: every pixel near the centre (well inside the polygon) is covered
    for (int y = 30; y < 50; ++y)
      for (int x = 30; x < 50; ++x) ASSERT_EQ(count[y * w + x], 1) << x << "," << y;
    EXPECT_GT(inside, 1500);
  }
}

TEST(RasterSpans, DegenerateTrianglesCoverNothing) {
  const std::int32_t xs[3] = {100, 5000, 9900}, ys[3] = {100, 5000, 9900};  // collinear
  int spans = 0;
  EXPECT_FALSE(engine::raster_spans(xs, ys, 64, 64, [&](int, int, int) { ++spans; }));
  const std::int32_t px[3] = {700, 700, 700}, py[3] = {900, 900, 900};  // a point
  EXPECT_FALSE(engine::raster_spans(px, py, 64, 64, [&](int, int, int) { ++spans; }));
  EXPECT_EQ(spans, 0);
}

// ---- full pipeline ----

struct Scene {
  arena::Arena mem{engine::raster_bytes(kW, kH) + (1 << 20), "raster-test"};
  engine::Raster r;
  engine::Mesh cube, ball, plane;
  engine::Material pal[4] = {{{200, 60, 50}, {200, 60, 50}, engine::Texture::kNone, 0, 0},
                             {{60, 160, 70}, {240, 240, 200}, engine::Texture::kStripes, 0, 20},
                             {{90, 90, 200}, {20, 20, 30}, engine::Texture::kSpots, 0, 12},
                             {{180, 180, 180}, {90, 90, 90}, engine::Texture::kChecker, 0, 2}};
  std::vector<std::uint8_t> rgb = std::vector<std::uint8_t>(3 * kW * kH);
  std::vector<std::uint8_t> gray = std::vector<std::uint8_t>(kW * kH);
  std::vector<std::uint16_t> ids = std::vector<std::uint16_t>(kW * kH);

  Scene() {
    engine::raster_init(r, mem, kW, kH);
    arena::Arena& a = mem;
    {
      engine::MeshBuilder b(a, 64, 64);
      b.box({0, 0, 0}, {0.25f, 0.25f, 0.25f}, 0);
      b.box({0, 0.35f, 0}, {0.1f, 0.1f, 0.1f}, 1);
      cube = b.finish(a);
    }
    {
      engine::MeshBuilder b(a, 256, 512);
      b.ellipsoid({0, 0, 0}, {0.2f, 0.2f, 0.2f}, 6, 10, 2);
      ball = b.finish(a);
    }
    {
      engine::MeshBuilder b(a, 8, 8);
      b.quad({-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, {3, 0, -3}, 3);  // faces +y
      plane = b.finish(a);
    }
  }
  engine::Camera camera_at(engine::Vec3 p, double yaw, double pitch) const {
    return engine::camera_from_pose(
        {p, engine::quat_from_yaw(yaw) * engine::quat_from_axis_angle({1, 0, 0}, pitch)});
  }
  void draw_default(const engine::Camera& cam) {
    engine::raster_begin(r, cam);
    engine::raster_draw(r, {&plane, {{0, 0, 0}, engine::quat_identity()}, pal, 3});
    engine::raster_draw(r, {&cube, {{0.3f, 0.25f, 1.5f}, engine::quat_from_yaw(0.5)}, pal, 1});
    engine::raster_draw(r, {&ball, {{-0.4f, 0.2f, 1.2f}, engine::quat_identity()}, pal, 2});
    engine::raster_resolve(r, rgb.data(), gray.data(), ids.data());
  }
  std::uint64_t hash() const {
    engine::Hasher h;
    h.add(rgb.data(), rgb.size());
    h.add(ids.data(), ids.size() * 2);
    h.add(r.inv_depth, sizeof(float) * kW * kH);
    return h.finish();
  }
  int count(std::uint16_t id) const {
    int n = 0;
    for (auto v : ids) n += v == id;
    return n;
  }
};

// Golden value: regenerate after an intentional rendering change with
//   build-render/engine_tests --gtest_filter=RasterScene.GoldenHash
// and copy the "actual" hash printed on failure into kGolden (say why in the commit).
TEST(RasterScene, GoldenHash) {
  Scene s;
  s.draw_default(s.camera_at({0, 0.9f, 0}, 0.0, 0.45));
  const std::uint64_t kGolden = 0xe2e18f53f41221a4ull;
  EXPECT_EQ(s.hash(), kGolden) << std::hex << "actual 0x" << s.hash();
  // and it is not trivially empty: all three instances are on screen
  EXPECT_GT(s.count(1), 500);
  EXPECT_GT(s.count(2), 500);
  EXPECT_GT(s.count(3), 5000);
}

TEST(RasterScene, SameInputsSameBytes) {
  Scene a, b;
  a.draw_default(a.camera_at({0.1f, 0.8f, -0.2f}, 0.2, 0.3));
  b.draw_default(b.camera_at({0.1f, 0.8f, -0.2f}, 0.2, 0.3));
  EXPECT_EQ(a.hash(), b.hash());
  EXPECT_EQ(a.rgb, b.rgb);
}

TEST(RasterScene, GrayIsBt601OfRgb) {
  Scene s;
  s.draw_default(s.camera_at({0, 0.9f, 0}, 0.0, 0.45));
  for (int i = 0; i < kW * kH; ++i)
    ASSERT_EQ(s.gray[i], engine::luma_bt601(s.rgb[3 * i], s.rgb[3 * i + 1], s.rgb[3 * i + 2]));
}

TEST(RasterScene, TexturesShowBothTones) {
  Scene s;
  s.draw_default(s.camera_at({0, 0.9f, 0}, 0.0, 0.45));
  // the spotted ball has both its base and spot colour on screen (tags with bit 0 set)
  int spot = 0, base = 0;
  for (int i = 0; i < kW * kH; ++i)
    if (s.ids[i] == 2) (s.r.tag[i] & 1 ? spot : base)++;
  EXPECT_GT(spot, 20);
  EXPECT_GT(base, 20);
}

TEST(RasterScene, NearerSurfaceWinsWhateverTheOrder) {
  Scene s;
  const engine::Camera cam = s.camera_at({0, 0.2f, 0}, 0.0, 0.0);
  const engine::Pose near{{0, 0.2f, 1.0f}, engine::quat_identity()};
  const engine::Pose far{{0, 0.2f, 2.0f}, engine::quat_identity()};
  for (int order = 0; order < 2; ++order) {
    engine::raster_begin(s.r, cam);
    if (order == 0) {
      engine::raster_draw(s.r, {&s.ball, near, s.pal, 7});
      engine::raster_draw(s.r, {&s.cube, far, s.pal, 8});
    } else {
      engine::raster_draw(s.r, {&s.cube, far, s.pal, 8});
      engine::raster_draw(s.r, {&s.ball, near, s.pal, 7});
    }
    engine::raster_resolve(s.r, nullptr, nullptr, s.ids.data());
    EXPECT_EQ(s.ids[150 * kW + 150], 7) << "order " << order;
    EXPECT_GT(s.count(8), 100) << "cube visible around the ball";
  }
}

TEST(RasterScene, BackFacesAreCulled) {
  Scene s;
  arena::Arena a(1 << 16, "quads");
  engine::MeshBuilder b(a, 8, 8);
  // a quad at z = 1 facing the camera (normal -z) and one facing away (normal +z)
  b.quad({-0.5f, -0.5f, 1}, {-0.5f, 0.5f, 1}, {0.5f, 0.5f, 1}, {0.5f, -0.5f, 1}, 0);
  engine::Mesh front = b.finish(a);
  ASSERT_LT(front.normals[0].z, 0.0f);
  engine::MeshBuilder b2(a, 8, 8);
  b2.quad({0.5f, -0.5f, 1}, {0.5f, 0.5f, 1}, {-0.5f, 0.5f, 1}, {-0.5f, -0.5f, 1}, 0);
  engine::Mesh back = b2.finish(a);
  const engine::Camera cam = s.camera_at({0, 0, 0}, 0.0, 0.0);
  engine::raster_begin(s.r, cam);
  engine::raster_draw(s.r, {&back, engine::pose_identity(), s.pal, 5});
  engine::raster_resolve(s.r, nullptr, nullptr, s.ids.data());
  EXPECT_EQ(s.count(5), 0);
  engine::raster_begin(s.r, cam);
  engine::raster_draw(s.r, {&front, engine::pose_identity(), s.pal, 5});
  engine::raster_resolve(s.r, nullptr, nullptr, s.ids.data());
  // a 1 m quad at 1 m with f = 150 px spans 150 x 150 pixels
  EXPECT_EQ(s.count(5), 150 * 150);
}

TEST(RasterScene, GeometryStraddlingTheNearPlaneIsClipped) {
  Scene s;
  // the camera stands on the floor plane's extent: the plane runs from behind to in front
  const engine::Camera cam = s.camera_at({0, 0.5f, 0}, 0.0, 0.3);
  engine::raster_begin(s.r, cam);
  engine::raster_draw(s.r, {&s.plane, engine::pose_identity(), s.pal, 3});
  engine::raster_resolve(s.r, nullptr, nullptr, s.ids.data());
  EXPECT_GT(s.r.stats.triangles_clipped, 0u);
  // the bottom rows (looking down at the floor right under the camera) are floor
  for (int x = 0; x < kW; ++x) EXPECT_EQ(s.ids[(kH - 1) * kW + x], 3);
  // and depth never exceeds the near plane
  for (int i = 0; i < kW * kH; ++i) ASSERT_LE(s.r.inv_depth[i], 1.0f / cam.near * 1.001f);
}

TEST(RasterScene, CameraTouchingAWallSeesTheWall) {
  Scene s;
  arena::Arena a(1 << 16, "wall");
  engine::MeshBuilder b(a, 8, 8);
  b.quad({-2, -2, 0.06f}, {-2, 2, 0.06f}, {2, 2, 0.06f}, {2, -2, 0.06f}, 0);  // 6 cm away
  engine::Mesh wall = b.finish(a);
  engine::raster_begin(s.r, s.camera_at({0, 0, 0}, 0.0, 0.0));
  engine::raster_draw(s.r, {&wall, engine::pose_identity(), s.pal, 9});
  engine::raster_resolve(s.r, nullptr, nullptr, s.ids.data());
  EXPECT_EQ(s.count(9), kW * kH);
  // a wall closer than the near plane is clipped away entirely (no garbage pixels)
  engine::raster_begin(s.r, s.camera_at({0, 0, 0.02f}, 0.0, 0.0));
  engine::raster_draw(s.r, {&wall, engine::pose_identity(), s.pal, 9});
  engine::raster_resolve(s.r, nullptr, nullptr, s.ids.data());
  EXPECT_EQ(s.count(9), 0);
}

TEST(RasterScene, EmptyViewIsBackgroundOnly) {
  Scene s;
  s.draw_default(s.camera_at({0, 0.9f, 0}, engine::detmath::kPi, -1.3));  // looking away, up
  EXPECT_EQ(s.count(0), kW * kH);
  EXPECT_GE(s.r.stats.draws_culled, 2u);  // cube and ball; the big floor's sphere overlaps
  for (int i = 0; i < kW * kH; ++i) ASSERT_EQ(s.rgb[3 * i], s.r.background[0]);
}

TEST(RasterScene, ZeroAllocationsPerFrame) {
  Scene s;
  const engine::Camera cam = s.camera_at({0, 0.9f, 0}, 0.0, 0.45);
  s.draw_default(cam);  // warm-up
  arena::AllocGuard guard;
  for (int i = 0; i < 5; ++i) s.draw_default(cam);
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(RasterMesh, ClosedPrimitivesFaceOutward) {
  arena::Arena a(1 << 20, "mesh");
  engine::MeshBuilder b(a, 1024, 2048);
  b.box({0, 0, 0}, {0.3f, 0.2f, 0.1f}, 0);
  engine::Mesh box = b.finish(a);
  b.cylinder({0, 0, 0}, 0.2f, 0.3f, 9, 0);
  engine::Mesh cyl = b.finish(a);
  b.ellipsoid({0, 0, 0}, {0.2f, 0.3f, 0.25f}, 5, 8, 0);
  engine::Mesh ell = b.finish(a);
  b.frustum({0, 0, 0}, 0.2f, 0.1f, 0.3f, 7, 0, 0);
  engine::Mesh fru = b.finish(a);
  for (const engine::Mesh* m : {&box, &cyl, &ell, &fru}) {
    ASSERT_GT(m->num_triangles, 0u);
    for (std::uint32_t t = 0; t < m->num_triangles; ++t) {
      const auto& tri = m->triangles[t];
      const engine::Vec3 c =
          (m->vertices[tri.v[0]] + m->vertices[tri.v[1]] + m->vertices[tri.v[2]]) * (1.0f / 3);
      if (engine::length(m->normals[t]) == 0) continue;  // pole slivers
      EXPECT_GT(engine::dot(m->normals[t], c), 0.0f) << "triangle " << t;
    }
  }
}

}  // namespace
