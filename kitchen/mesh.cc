#include "kitchen/mesh.h"

#include "engine/detmath.h"
#include "engine/raster_mesh.h"

namespace kitchen {
namespace {

using engine::MeshBuilder;
using engine::Pose;
using engine::Quat;
using engine::Vec3;

// Builder capacities per part: the most detailed part (a fridge body with shelves, or an
// ellipsoid of 6 x 10) stays far below; past them MeshBuilder throws CapacityError.
constexpr int kPartVertices = 2048;
constexpr int kPartTriangles = 4096;

enum : std::uint16_t { M0 = 0, M1 = 1, M2 = 2, M3 = 3 };

// Rotation taking canonical +z (the front in the builders below) to the object's front.
Quat front_rotation(const ObjectSpec& s) {
  const Vec3 f = front_direction(s);
  double yaw = 0;
  if (f.x > 0.5f) yaw = engine::detmath::kHalfPi;
  if (f.x < -0.5f) yaw = -engine::detmath::kHalfPi;
  if (f.z < -0.5f) yaw = engine::detmath::kPi;
  return engine::quat_from_yaw(yaw);
}

// Half extents in the canonical frame (front = +z).
Vec3 canonical_half(const ObjectSpec& s) {
  const Vec3 f = front_direction(s);
  return f.x != 0 ? Vec3{s.half.z, s.half.y, s.half.x} : s.half;
}

void primitives(MeshBuilder& b, const engine::Compound& c, std::uint16_t mat) {
  for (const engine::Primitive& p : c) {
    switch (p.kind) {
      case engine::ShapeKind::Box:
        b.box(p.local, p.half, mat);
        break;
      case engine::ShapeKind::Cylinder:
        b.cylinder(p.local, p.half.x, p.half.y, 12, mat);
        break;
      case engine::ShapeKind::Sphere:
        b.ellipsoid(p.local, p.half, 5, 8, mat);
        break;
    }
  }
}

// A thin disc whose axis is local x (slices of round food).
void disc_x(MeshBuilder& b, Vec3 h, std::uint16_t mat, int seg) {
  b.set_transform({{0, 0, 0}, engine::quat_from_axis_angle({0, 0, 1}, engine::detmath::kHalfPi)});
  b.cylinder({0, 0, 0}, h.y < h.z ? h.y : h.z, h.x, seg, mat);
  b.set_transform(engine::pose_identity());
}

// Builds the parts of one object into `out`.
void build_object(const Model& m, int id, MeshBuilder& b, arena::Arena& mem, ObjectMeshes& out) {
  const ObjectSpec& s = m.objects[id];
  const Vec3 h = s.half;
  const Quat qf = front_rotation(s);
  const Vec3 c = canonical_half(s);
  auto finish = [&](MeshPart part) { out.part[part] = b.finish(mem); };
  auto canon = [&]() { b.set_transform({{0, 0, 0}, qf}); };
  switch (s.type) {
    case ObjectType::Floor: {
      // 0.5 m tiles as geometry (two materials), not a per-pixel texture: the floor is the
      // largest surface on screen, so this keeps the rasterizer on its fastest path
      primitives(b, s.shape, M0);
      const float tile = 0.5f, top = h.y + 0.001f;
      const int nx = static_cast<int>(2 * h.x / tile + 0.5f),
                nz = static_cast<int>(2 * h.z / tile + 0.5f);
      for (int i = 0; i < nx; ++i)
        for (int k = 0; k < nz; ++k) {
          if ((i + k) % 2 == 0) continue;  // the box top shows through as the other colour
          const float x0 = -h.x + tile * static_cast<float>(i),
                      z0 = -h.z + tile * static_cast<float>(k);
          b.quad({x0, top, z0}, {x0, top, z0 + tile}, {x0 + tile, top, z0 + tile},
                 {x0 + tile, top, z0}, M1);
        }
      finish(kPartBody);
      break;
    }
    case ObjectType::Wall:
    case ObjectType::DiningTable:
    case ObjectType::SinkBasin:
      primitives(b, s.shape, M0);
      finish(kPartBody);
      break;
    case ObjectType::CounterTop:
    case ObjectType::Sink: {
      // cabinet below a 4 cm top slab; cabinet doors are darker panels on the front
      if (s.type == ObjectType::Sink) {
        // the sink's collision primitives already leave the basin hole open
        primitives(b, s.shape, M0);
      } else {
        b.box({0, -0.02f, 0}, {h.x, h.y - 0.02f, h.z}, M0);
        b.box({0, h.y - 0.02f, 0}, {h.x, 0.02f, h.z}, M1);
      }
      canon();
      const float door_w = 0.28f;
      const int n = static_cast<int>(2 * c.x / (door_w + 0.04f));
      for (int k = 0; k < n; ++k) {
        const float x = -c.x + (door_w + 0.04f) * (static_cast<float>(k) + 0.5f) + 0.02f;
        b.box({x, -0.05f, c.z + 0.005f}, {door_w / 2, h.y - 0.15f, 0.005f}, M2);
      }
      finish(kPartBody);
      break;
    }
    case ObjectType::Fridge:
    case ObjectType::Microwave: {
      primitives(b, s.shape, s.type == ObjectType::Fridge ? M0 : M1);  // the shell
      canon();
      // inside back panel: shelves pattern (fridge) / the cavity lit when on (microwave)
      b.box({0, 0, -c.z + 0.06f}, {c.x - 0.03f, c.y - 0.03f, 0.004f},
            s.type == ObjectType::Fridge ? M1 : M3);
      finish(kPartBody);
      // door: hinged on the canonical -x edge of the front face, extends along +x
      const float t = s.type == ObjectType::Fridge ? 0.04f : 0.025f;
      const Vec3 hinge_c{-c.x, 0, c.z + t / 2};
      out.hinge = {engine::rotate(qf, hinge_c), qf};
      b.box({c.x, 0, 0}, {c.x, c.y, t / 2}, M0);
      if (s.type == ObjectType::Fridge) {
        b.box({2 * c.x - 0.06f, 0.1f, t / 2 + 0.02f}, {0.015f, 0.25f, 0.02f}, M2);    // handle
        b.box({c.x, c.y * 0.2f, t / 2 + 0.002f}, {c.x - 0.01f, 0.006f, 0.002f}, M2);  // gap
      } else {
        b.box({c.x * 0.8f, 0, t / 2 + 0.002f}, {c.x * 0.6f, c.y * 0.7f, 0.002f}, M2);  // window
        b.box({2 * c.x - 0.04f, 0, t / 2 + 0.01f}, {0.01f, c.y * 0.6f, 0.01f}, M2);
      }
      finish(kPartDoor);
      break;
    }
    case ObjectType::CoffeeMachine: {
      primitives(b, s.shape, M0);
      canon();
      // spout under the head, a power light on the front
      b.cylinder({0, c.y - 0.12f, 0.0f}, 0.015f, 0.02f, 6, M2);
      b.box({0, c.y - 0.04f, c.z + 0.003f}, {0.03f, 0.015f, 0.004f}, M3);
      finish(kPartBody);
      break;
    }
    case ObjectType::Faucet: {
      canon();
      b.cylinder({0, -h.y * 0.2f, -c.z * 0.3f}, 0.015f, h.y * 0.8f, 8, M0);
      b.box({0, h.y - 0.015f, 0.05f}, {0.012f, 0.012f, 0.07f}, M0);  // spout, towards the basin
      b.box({0, h.y * 0.3f, -c.z * 0.3f - 0.03f}, {0.01f, 0.02f, 0.02f}, M2);  // tap handle
      finish(kPartBody);
      canon();
      // water stream from the spout tip down into the basin
      b.box({0, h.y - 0.03f - 0.16f, 0.11f}, {0.008f, 0.16f, 0.008f}, M3);
      finish(kPartOn);
      break;
    }
    case ObjectType::Stove: {
      b.box({0, -0.02f, 0}, {h.x, h.y - 0.02f, h.z}, M0);
      b.box({0, h.y - 0.02f, 0}, {h.x, 0.02f, h.z}, M2);  // dark cook top
      canon();
      b.box({0, -0.12f, c.z + 0.005f}, {c.x - 0.06f, 0.22f, 0.005f}, M2);  // oven window
      b.box({0, 0.14f, c.z + 0.02f}, {c.x - 0.1f, 0.012f, 0.012f}, M1);    // oven handle
      finish(kPartBody);
      break;
    }
    case ObjectType::StoveBurner:
      b.cylinder({0, 0, 0}, h.x * 0.95f, h.y, 12, M0);
      b.cylinder({0, h.y + 0.002f, 0}, h.x * 0.6f, 0.002f, 12, M3);  // the element that glows
      finish(kPartBody);
      break;
    case ObjectType::StoveKnob: {
      canon();
      b.set_transform(
          {{0, 0, 0}, qf * engine::quat_from_axis_angle({1, 0, 0}, engine::detmath::kHalfPi)});
      b.cylinder({0, 0, 0}, c.x, c.z, 8, M0);  // axis points out of the stove front
      finish(kPartBody);
      canon();
      b.box({0, c.y * 0.5f, c.z + 0.002f}, {0.004f, c.y * 0.5f, 0.003f}, M1);  // pointer up
      finish(kPartOff);
      canon();
      b.box({c.x * 0.5f, 0, c.z + 0.002f}, {c.x * 0.5f, 0.004f, 0.003f}, M3);  // pointer turned
      finish(kPartOn);
      break;
    }
    case ObjectType::Toaster: {
      primitives(b, s.shape, M0);
      // dark slot floors, glowing when on
      const engine::Primitive& base = s.shape[0];
      b.box({base.local.x, base.local.y + base.half.y + 0.002f, base.local.z},
            {base.half.x - 0.01f, 0.002f, base.half.z - 0.01f}, M3);
      finish(kPartBody);
      canon();
      b.box({c.x + 0.012f, c.y * 0.6f, 0}, {0.012f, 0.012f, 0.03f}, M2);  // lever up
      finish(kPartOff);
      canon();
      b.box({c.x + 0.012f, -c.y * 0.4f, 0}, {0.012f, 0.012f, 0.03f}, M2);  // lever down
      finish(kPartOn);
      break;
    }
    case ObjectType::Bread:
      // a loaf: a box base under a rounded top, ends slightly paler
      b.box({0, -h.y * 0.35f, 0}, {h.x * 0.97f, h.y * 0.65f, h.z}, M0);
      b.ellipsoid({0, h.y * 0.2f, 0}, {h.x, h.y * 0.8f, h.z}, 3, 10, M0);
      b.box({h.x * 0.97f, -h.y * 0.35f, 0}, {0.002f, h.y * 0.6f, h.z * 0.9f}, M1);
      b.box({-h.x * 0.97f, -h.y * 0.35f, 0}, {0.002f, h.y * 0.6f, h.z * 0.9f}, M1);
      finish(kPartBody);
      break;
    case ObjectType::BreadSliced:
      b.box({0, 0, 0}, {h.x, h.y * 0.9f, h.z * 0.92f}, M1);   // crumb
      b.box({0, h.y * 0.9f, 0}, {h.x, h.y * 0.1f, h.z}, M0);  // top crust
      b.box({0, 0, h.z * 0.96f}, {h.x * 0.98f, h.y * 0.9f, h.z * 0.04f}, M0);
      b.box({0, 0, -h.z * 0.96f}, {h.x * 0.98f, h.y * 0.9f, h.z * 0.04f}, M0);
      finish(kPartBody);
      break;
    case ObjectType::Egg:
      b.ellipsoid({0, 0, 0}, {h.x * 0.85f, h.y, h.z * 0.85f}, 6, 10, M0);
      finish(kPartBody);
      // broken: the white spread flat, a yolk dome, two shell halves
      b.cylinder({0, -h.y + 0.003f, 0}, h.x * 1.4f, 0.003f, 12, M1);
      b.ellipsoid({0, -h.y + 0.006f, 0}, {h.x * 0.5f, h.y * 0.3f, h.x * 0.5f}, 3, 8, M3);
      b.ellipsoid({h.x * 1.3f, -h.y * 0.6f, 0}, {h.x * 0.6f, h.y * 0.4f, h.x * 0.6f}, 3, 6, M0);
      finish(kPartBroken);
      break;
    case ObjectType::Cup:
      b.cylinder({0, 0, 0}, h.x * 0.8f, h.y, 10, M0, /*open_top=*/true);
      b.box({h.x * 0.9f, 0, 0}, {h.x * 0.15f, h.y * 0.5f, h.x * 0.12f}, M0);  // handle
      finish(kPartBody);
      b.cylinder({0, h.y * 0.45f, 0}, h.x * 0.78f, 0.004f, 10, M3);  // water surface
      finish(kPartFilled);
      break;
    case ObjectType::Plate:
      b.frustum({0, 0, 0}, h.x * 0.7f, h.x, h.y, 14, M0, M0);
      b.cylinder({0, h.y + 0.001f, 0}, h.x * 0.62f, 0.001f, 14, M1);  // well
      finish(kPartBody);
      break;
    case ObjectType::Pot:
    case ObjectType::Pan: {
      const bool pot = s.type == ObjectType::Pot;
      b.cylinder({0, 0, 0}, h.x * (pot ? 0.85f : 0.75f), h.y, 12, M0, /*open_top=*/true);
      if (pot) {
        b.box({h.x * 0.92f, h.y * 0.6f, 0}, {h.x * 0.08f, 0.008f, 0.02f}, M2);
        b.box({-h.x * 0.92f, h.y * 0.6f, 0}, {h.x * 0.08f, 0.008f, 0.02f}, M2);
      } else {
        b.box({h.x * 1.3f, h.y * 0.3f, 0}, {h.x * 0.55f, 0.008f, 0.015f}, M2);  // long handle
      }
      finish(kPartBody);
      b.cylinder({0, h.y * 0.3f, 0}, h.x * (pot ? 0.83f : 0.73f), 0.004f, 12, M3);
      finish(kPartFilled);
      break;
    }
    case ObjectType::Tomato:
      b.ellipsoid({0, 0, 0}, {h.x, h.y * 0.85f, h.z}, 5, 10, M0);
      b.box({0, h.y * 0.85f, 0}, {0.012f, 0.005f, 0.004f}, M1);  // calyx
      b.box({0, h.y * 0.85f, 0}, {0.004f, 0.005f, 0.012f}, M1);
      finish(kPartBody);
      break;
    case ObjectType::Apple:
      b.ellipsoid({0, -h.y * 0.05f, 0}, {h.x, h.y * 0.9f, h.z}, 5, 10, M0);
      b.cylinder({0, h.y * 0.9f, 0}, 0.003f, 0.012f, 4, M2);          // stem
      b.box({0.008f, h.y * 0.95f, 0}, {0.008f, 0.002f, 0.004f}, M1);  // leaf
      finish(kPartBody);
      break;
    case ObjectType::Lettuce:
      b.ellipsoid({0, 0, 0}, {h.x, h.y * 0.85f, h.z}, 5, 9, M0);
      b.ellipsoid({0, h.y * 0.3f, 0}, {h.x * 0.75f, h.y * 0.65f, h.z * 0.75f}, 4, 7, M1);
      finish(kPartBody);
      break;
    case ObjectType::Potato:
      b.ellipsoid({0, 0, 0}, h, 4, 8, M0);
      finish(kPartBody);
      break;
    case ObjectType::TomatoSliced:
    case ObjectType::LettuceSliced:
    case ObjectType::AppleSliced:
    case ObjectType::PotatoSliced:
      disc_x(b, h, M0, 10);
      // a skin-coloured rim band, a little wider than the flesh
      b.set_transform(
          {{0, 0, 0}, engine::quat_from_axis_angle({0, 0, 1}, engine::detmath::kHalfPi)});
      b.cylinder({0, 0, 0}, (h.y < h.z ? h.y : h.z) * 1.02f, h.x * 0.6f, 10, M1);
      finish(kPartBody);
      break;
    case ObjectType::Knife:
      b.box({h.x * 0.35f, 0, 0}, {h.x * 0.65f, h.y * 0.25f, h.z * 0.9f}, M0);   // blade
      b.box({-h.x * 0.65f, 0, 0}, {h.x * 0.35f, h.y * 0.8f, h.z * 0.55f}, M1);  // handle
      finish(kPartBody);
      break;
    case ObjectType::Spatula:
      b.box({h.x * 0.55f, -h.y * 0.5f, 0}, {h.x * 0.45f, h.y * 0.3f, h.z}, M0);  // head
      b.box({-h.x * 0.45f, 0, 0}, {h.x * 0.55f, h.y * 0.6f, h.z * 0.25f}, M1);   // handle
      finish(kPartBody);
      break;
  }
  // sliceable: the kept end piece is one slice of the slice type
  if (s.num_slices > 0 && out.part[kPartSliced].num_triangles == 0) {
    ObjectSpec tmp = s;
    tmp.type = catalog(s.type).slice_type;
    tmp.half = catalog(tmp.type).half;
    tmp.num_slices = 0;
    ObjectMeshes slice{};
    // build with the slice type's builder, in this object's frame
    Model one;
    one.num_objects = 1;
    one.objects[0] = tmp;
    build_object(one, 0, b, mem, slice);
    out.part[kPartSliced] = slice.part[kPartBody];
  }
}

}  // namespace

engine::Vec3 front_direction(const ObjectSpec& s) {
  // towards the room centre (0, 0) along the dominant horizontal axis; ties go to -z
  const float x = s.pose0.p.x, z = s.pose0.p.z;
  const float ax = x < 0 ? -x : x, az = z < 0 ? -z : z;
  if (ax > az) return {x > 0 ? -1.0f : 1.0f, 0, 0};
  return {0, 0, z > 0 ? -1.0f : 1.0f};
}

void build_meshes(const Model& m, arena::Arena& mem, KitchenMeshes& out) {
  out = KitchenMeshes{};
  // the builder's scratch stays in `mem` (meshes are allocated after it): ~100 KB
  MeshBuilder b(mem, kPartVertices, kPartTriangles);
  for (int id = 0; id < m.num_objects; ++id) {
    build_object(m, id, b, mem, out.obj[id]);
    for (const engine::Mesh& p : out.obj[id].part) out.total_triangles += p.num_triangles;
  }
}

}  // namespace kitchen
