// Camera, geometric visibility and the oracle features (docs/kitchen.md "Visibility").
#include "kitchen/visibility.h"

#include <algorithm>
#include <cmath>

#include "kitchen/rules.h"

namespace kitchen {

namespace {

using engine::Vec3;

// sin/cos of the yaw steps and pitch steps, exact to float (no libm at run time)
constexpr float kYawSin[4] = {0, 1, 0, -1};
constexpr float kYawCos[4] = {1, 0, -1, 0};
constexpr float kSin30 = 0.5f, kCos30 = 0.866025403784438647f;
constexpr float kPitchSin[kNumPitches] = {-kCos30, -kSin30, 0, kSin30, kCos30};
constexpr float kPitchCos[kNumPitches] = {kSin30, kCos30, 1, kCos30, kSin30};
constexpr float kNear = 0.05f;  // m: corners closer than this are clamped to it
constexpr float kHalfImage = kImageSize * 0.5f;
constexpr float kFocal = kHalfImage;  // tan(45°) = 1

// Segment eye->p (t in (0, 1)) against a box: slab test.
bool segment_hits(Vec3 a, Vec3 b, const engine::Aabb& box) {
  float t0 = 0.0f, t1 = 1.0f - 1e-4f;
  const float o[3] = {a.x, a.y, a.z}, dv[3] = {b.x - a.x, b.y - a.y, b.z - a.z};
  const float lo[3] = {box.lo.x, box.lo.y, box.lo.z}, hi[3] = {box.hi.x, box.hi.y, box.hi.z};
  for (int k = 0; k < 3; ++k) {
    if (std::fabs(dv[k]) < 1e-9f) {
      if (o[k] <= lo[k] || o[k] >= hi[k]) return false;
      continue;
    }
    const float inv = 1.0f / dv[k];
    float ta = (lo[k] - o[k]) * inv, tb = (hi[k] - o[k]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 >= t1) return false;
  }
  return true;
}

bool unblocked(const Model& m, Vec3 eye, Vec3 p, int self) {
  const engine::Aabb seg{{std::min(eye.x, p.x), std::min(eye.y, p.y), std::min(eye.z, p.z)},
                         {std::max(eye.x, p.x), std::max(eye.y, p.y), std::max(eye.z, p.z)}};
  for (int k = 0; k < m.num_occluders; ++k) {
    if (m.occluder_owner[k] == self) continue;
    if (!engine::overlaps(seg, m.occluders[k])) continue;
    if (segment_hits(eye, p, m.occluders[k])) return false;
  }
  return true;
}

}  // namespace

Camera camera(const Model&, const Data& d) {
  Camera c;
  const int y = d.agent_yaw & 3;
  const int p = d.agent_pitch < kNumPitches ? d.agent_pitch : kPitchZeroIndex;
  const float sy = kYawSin[y], cy = kYawCos[y], sp = kPitchSin[p], cp = kPitchCos[p];
  c.eye = {cell_coord(d.agent_ix), kEyeHeight, cell_coord(d.agent_iz)};
  c.yaw = static_cast<float>(y) * static_cast<float>(engine::detmath::kHalfPi);
  c.pitch = static_cast<float>(p - kPitchZeroIndex) * static_cast<float>(engine::detmath::kPi / 6);
  c.forward = {sy * cp, -sp, cy * cp};
  c.right = {cy, 0, -sy};
  c.up = {sy * sp, cp, cy * sp};
  c.fov_y = static_cast<float>(engine::detmath::kHalfPi);
  return c;
}

engine::Vec3 hand_position(const Model&, const Data& d) {
  const int y = d.agent_yaw & 3;
  return {cell_coord(d.agent_ix) + kHandAhead * kYawSin[y], kEyeHeight - kHandBelowEye,
          cell_coord(d.agent_iz) + kHandAhead * kYawCos[y]};
}

static float distance_to_bounds(Vec3 p, const engine::Aabb& b) {
  const Vec3 q{std::clamp(p.x, b.lo.x, b.hi.x), std::clamp(p.y, b.lo.y, b.hi.y),
               std::clamp(p.z, b.lo.z, b.hi.z)};
  return engine::length(q - p);
}

float eye_distance(const Model& m, const Data& d, int id) {
  return distance_to_bounds(camera(m, d).eye, d.aabb[id]);
}

void refresh_visible_geometric(const Model& m, Data& d) {
  const Camera c = camera(m, d);
  std::uint16_t ids[kMaxObjects];
  float areas[kMaxObjects];
  int n = 0;
  for (int i = 0; i < m.num_objects; ++i) {
    if (!m.objects[i].interactable || !d.active[i] || d.held[i]) continue;
    const engine::Aabb& b = d.aabb[i];
    // project the 8 corners; the clipped screen rectangle is the area proxy
    float u0 = 1e30f, u1 = -1e30f, v0 = 1e30f, v1 = -1e30f;
    bool any_front = false;
    for (int k = 0; k < 8; ++k) {
      const Vec3 q{(k & 1) ? b.hi.x : b.lo.x, (k & 2) ? b.hi.y : b.lo.y, (k & 4) ? b.hi.z : b.lo.z};
      const Vec3 r = q - c.eye;
      float z = engine::dot(r, c.forward);
      if (z > kNear) any_front = true;
      z = std::max(z, kNear);
      const float u = kHalfImage + kFocal * engine::dot(r, c.right) / z;
      const float v = kHalfImage - kFocal * engine::dot(r, c.up) / z;
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    if (!any_front) continue;
    u0 = std::max(u0, 0.0f), v0 = std::max(v0, 0.0f);
    u1 = std::min(u1, static_cast<float>(kImageSize)),
    v1 = std::min(v1, static_cast<float>(kImageSize));
    if (u1 <= u0 || v1 <= v0) continue;
    const float area = (u1 - u0) * (v1 - v0);
    if (area <= kMinVisiblePixels) continue;
    if (held_ancestor(d, i) || inside_closed(m, d, i)) continue;
    const Vec3 mid = (b.lo + b.hi) * 0.5f;
    const Vec3 top{mid.x, b.hi.y - 1e-3f, mid.z};
    if (!unblocked(m, c.eye, mid, i) && !unblocked(m, c.eye, top, i)) continue;
    // insertion by (area desc, id asc)
    int k = n++;
    while (k > 0 && areas[k - 1] < area) {
      ids[k] = ids[k - 1];
      areas[k] = areas[k - 1];
      --k;
    }
    ids[k] = static_cast<std::uint16_t>(i);
    areas[k] = area;
  }
  d.visible.clear();
  for (int k = 0; k < n && k < kMaxVisible; ++k) d.visible.push_back(ids[k]);
}

void oracle_features(const Model& m, const Data& d, int id, float* out) {
  for (int k = 0; k < kOracleFeatures; ++k) out[k] = 0.0f;
  if (id < 0 || id >= m.num_objects) return;
  out[oracle::kCategory] = static_cast<float>(d.type[id]);
  out[oracle::kInsideOf] = d.parent[id] != kNone ? 1.0f : 0.0f;
  bool contains = false;
  for (int j = 0; j < m.num_objects && !contains; ++j) contains = d.active[j] && d.parent[j] == id;
  out[oracle::kContains] = contains ? 1.0f : 0.0f;
  out[oracle::kDistance] = eye_distance(m, d, id);
  bool vis = false;
  for (std::uint16_t v : d.visible) vis |= v == id;
  out[oracle::kVisible] = vis ? 1.0f : 0.0f;
  out[oracle::kToggled] = d.toggled[id];
  out[oracle::kBroken] = d.broken[id];
  out[oracle::kFilledWithLiquid] = d.filled[id];
  out[oracle::kDirty] = d.dirty[id];
  out[oracle::kCooked] = d.cooked[id];
  out[oracle::kSliced] = d.sliced[id];
  out[oracle::kOpen] = d.open[id];
  out[oracle::kPickedUp] = d.held[id];
  out[oracle::kTemperature] =
      d.temperature[id] == 1 ? 1.0f : (d.temperature[id] == 2 ? -1.0f : 0.0f);
}

const char* visibility_name(Visibility v) {
  switch (v) {
    case Visibility::Geometric:
      return "geometric";
    case Visibility::Rendered:
      return "rendered";
    case Visibility::RenderedBox:
      return "pixel-box";
  }
  return "unknown";
}

bool parse_visibility(const std::string& name, Visibility* out) {
  for (const Visibility v : {Visibility::Geometric, Visibility::Rendered, Visibility::RenderedBox})
    if (name == visibility_name(v)) {
      *out = v;
      return true;
    }
  return false;
}

bool parse_rendered_visibility(const std::string& name, Visibility* out) {
  Visibility v;
  if (!parse_visibility(name, &v) || !renders_visible(v)) return false;
  *out = v;
  return true;
}

}  // namespace kitchen
