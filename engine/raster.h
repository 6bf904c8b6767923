// Software rasterizer: flat-shaded, z-buffered triangles into fixed buffers.
//
//   arena::Arena mem(engine::raster_bytes(300, 300) + 4096, "raster");
//   engine::Raster r;
//   engine::raster_init(r, mem, 300, 300);                 // the only allocation
//   engine::raster_begin(r, camera);                       // camera: pose + 90 deg FOV
//   engine::raster_draw(r, {&mesh, pose, palette, instance});   // as many as needed
//   engine::raster_resolve(r, rgb, gray, ids);             // any pointer may be null
//
// Why it looks like this:
// - Vertices are snapped to fixed point (kSubpixelBits) and coverage is decided by exact
//   integer edge functions with the top-left rule, so two triangles sharing an edge cover
//   every pixel exactly once and results are bit-identical everywhere.
// - Shading is flat (Lambert per face, computed once per triangle) with two-tone
//   procedural textures, so each pixel stores an inverse depth, its BT.601 gray and a
//   16-bit "tag" (triangle slot << 1 | texture bit). raster_resolve() turns tags into RGB
//   and instance ids by table lookup: the inner loop stays a tight depth test (AVX2).
// - Depth is stored as 1/z (view-space metres^-1): it interpolates linearly in screen
//   space, 0 means "nothing drawn", and nearer means larger.
#pragma once

#include <cstddef>
#include <cstdint>

#include "arena/arena.h"
#include "engine/math.h"

namespace engine {

// Fixed-point precision of screen positions: 1/256 pixel, as GPUs use (8 sub-pixel bits).
inline constexpr int kSubpixelBits = 8;
// Tags hold a 15-bit triangle slot; past this many drawn triangles per frame,
// raster_draw throws arena::CapacityError (the whole kitchen is a few thousand).
inline constexpr int kMaxFrameTriangles = 32767;
// Spare elements after the depth, tag and gray buffers (never part of the frame): vector
// loops may read or rewrite up to 16 elements past the end of the last row.
inline constexpr int kFramePad = 16;
// Largest mesh a single draw may have (vertices are transformed into fixed scratch).
inline constexpr int kMaxMeshVertices = 4096;

enum class Texture : std::uint8_t {
  kNone = 0,
  kSpots,    // round spots on a 3D lattice (dirt, cracks, seeds)
  kStripes,  // bands along local y (fridge shelves, grill marks)
  kChecker,  // 3D checkerboard (floor tiles)
};

// A surface colour. Textured surfaces take `color2` where the pattern says so.
struct Material {
  std::uint8_t color[3];
  std::uint8_t color2[3];
  Texture texture;
  std::uint8_t emissive;  // 1: not shaded (lit burners, lamps)
  float frequency;        // pattern cells per metre (local mesh coordinates)
};

struct MeshTriangle {
  std::uint16_t v[3];      // counter-clockwise seen from outside
  std::uint16_t material;  // index into the draw's palette
};

// An indexed triangle mesh in its local frame (memory owned by whoever built it).
struct Mesh {
  const Vec3* vertices = nullptr;
  const MeshTriangle* triangles = nullptr;
  const Vec3* normals = nullptr;  // one unit normal per triangle
  std::uint32_t num_vertices = 0;
  std::uint32_t num_triangles = 0;
  Vec3 center{0, 0, 0};  // bounding sphere, for whole-draw frustum culling
  float radius = 0;
};

// Fills normals, center and radius from vertices and triangles.
void mesh_finish(Mesh& mesh, Vec3* normals_out);

struct DrawItem {
  const Mesh* mesh;
  Pose pose;                // mesh local -> world
  const Material* palette;  // indexed by MeshTriangle::material
  std::uint16_t instance;   // written to the id buffer; 0 is reserved for "nothing"
};

// A pinhole camera given by its eye and orthonormal basis: a point p projects to
// u = W/2 + f * dot(p - eye, right) / z, v = H/2 - f * dot(p - eye, up) / z with
// z = dot(p - eye, forward) and f = (W/2) / tan(fov_x / 2). Either handedness of the
// basis is accepted (kitchen::camera() uses right x up = forward); back faces are found
// from the projected winding accordingly.
struct Camera {
  Vec3 eye{0, 0, 0};
  Vec3 right{1, 0, 0}, up{0, 1, 0}, forward{0, 0, 1};
  double fov_x = 1.5707963267948966;  // horizontal field of view, radians (90 deg)
  float near = 0.05f;                 // metres; geometry nearer than this is clipped away
};
// Camera at pose p looking along its local +z, local +y up, image right = local +x.
Camera camera_from_pose(const Pose& p);

// Light: one directional light plus ambient; shade = ambient + diffuse * max(0, n . -dir).
struct Light {
  Vec3 direction{0.45f, -0.7f, 0.55f};  // travels down, towards +x and +z
  float ambient = 0.55f;
  float diffuse = 0.5f;
};

struct RasterStats {
  std::uint32_t draws = 0, draws_culled = 0;
  std::uint32_t triangles = 0, triangles_clipped = 0, triangles_drawn = 0;
};

// Everything the rasterizer writes; buffers come from the arena given to raster_init.
struct Raster {
  int width = 0, height = 0;
  float* inv_depth = nullptr;    // width*height, 1/z per pixel, 0 = empty
  std::uint16_t* tag = nullptr;  // width*height, (slot << 1) | texture bit, 0 = empty
  std::uint8_t* gray = nullptr;  // width*height, BT.601 luma, written while drawing
  // per tag: resolved colour, gray and instance (slot 0 = background)
  std::uint8_t (*tag_rgb)[3] = nullptr;
  std::uint8_t* tag_gray = nullptr;
  std::uint16_t* slot_instance = nullptr;
  int slots_used = 0;
  // per-draw scratch
  Vec3* view = nullptr;                 // view-space vertices
  std::int32_t (*screen)[2] = nullptr;  // fixed-point screen positions (valid if z >= near)
  // camera, derived at raster_begin
  Camera camera;
  Light light;
  float focal = 0, cx = 0, cy = 0;
  bool front_positive = true;  // sign of a front face's projected area (basis handedness)
  std::uint8_t background[3] = {24, 24, 28};  // callers may change it before raster_begin
  RasterStats stats;
};

// Bytes raster_init takes from its arena for a width x height target.
std::size_t raster_bytes(int width, int height);

void raster_init(Raster& r, arena::Arena& mem, int width, int height);
// Clears the buffers and sets the camera for the frame.
void raster_begin(Raster& r, const Camera& camera);
void raster_draw(Raster& r, const DrawItem& item);
// Resolves tags into caller-owned buffers (rgb: 3*w*h, gray: w*h, ids: w*h); null = skip.
void raster_resolve(const Raster& r, std::uint8_t* rgb, std::uint8_t* gray, std::uint16_t* ids);

// ITU-R BT.601 luma with integer weights 77/150/29 (sum 256), rounded.
inline std::uint8_t luma_bt601(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  return static_cast<std::uint8_t>((77 * r + 150 * g + 29 * b + 128) >> 8);
}

// The exact coverage rule used by raster_draw, exposed for tests: calls
// span(y, x_first, x_last) for every covered row of the triangle given in fixed-point
// screen coordinates (pixel centres at (x + 0.5, y + 0.5)); returns false if the
// triangle is degenerate. Either winding is accepted.
template <class SpanFn>
bool raster_spans(const std::int32_t x[3], const std::int32_t y[3], int width, int height,
                  SpanFn&& span);

}  // namespace engine

#include "engine/raster_spans.inl"
