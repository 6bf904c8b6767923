#include "kitchen/observation.h"

#include <cstring>
#include <memory>
#include <stdexcept>

#include "engine/image.h"
#include "kitchen/step.h"

namespace kitchen {
namespace {

// Per-instance pixel statistics of one frame (index = object id + 1).
struct InstanceStats {
  std::uint32_t count[kMaxObjects + 1];
  std::int16_t x0[kMaxObjects + 1], y0[kMaxObjects + 1], x1[kMaxObjects + 1], y1[kMaxObjects + 1];
};

void gather_stats(const std::uint16_t* ids, InstanceStats& s) {
  for (int i = 0; i <= kMaxObjects; ++i) {
    s.count[i] = 0;
    s.x0[i] = s.y0[i] = kImageSize;
    s.x1[i] = s.y1[i] = 0;
  }
  // runs of equal ids per row: one bounds update per run instead of per pixel
  for (int y = 0; y < kImageSize; ++y) {
    const std::uint16_t* row = ids + y * kImageSize;
    int x = 0;
    while (x < kImageSize) {
      const std::uint16_t v = row[x];
      int e = x + 1;
      while (e < kImageSize && row[e] == v) ++e;
      if (v != 0 && v <= kMaxObjects) {
        s.count[v] += static_cast<std::uint32_t>(e - x);
        if (x < s.x0[v]) s.x0[v] = static_cast<std::int16_t>(x);
        if (e > s.x1[v]) s.x1[v] = static_cast<std::int16_t>(e);
        if (y < s.y0[v]) s.y0[v] = static_cast<std::int16_t>(y);
        if (y + 1 > s.y1[v]) s.y1[v] = static_cast<std::int16_t>(y + 1);
      }
      x = e;
    }
  }
}

bool carried(const Data& d, int id) {
  return d.held[id] || held_ancestor(d, id);
}

}  // namespace

void observe(const Model& m, Data& d, Renderer& r, Observation& obs, const ObserveOptions& opt) {
  if (opt.patch_size != kPatchSmall && opt.patch_size != kPatchLarge)
    throw std::invalid_argument("observe: patch size must be 32 or 64");
  render(m, d, r);
  engine::resize_area(r.gray, kImageSize, {0, 0, kImageSize, kImageSize}, obs.ego, kEgoSize,
                      kEgoSize);
  InstanceStats st;
  gather_stats(r.ids, st);

  if (m.cfg.visibility == Visibility::Rendered) {
    // candidates ordered by (pixels desc, id asc): insertion into a fixed list
    std::uint16_t order[kMaxObjects];
    int n = 0;
    for (int id = 0; id < m.num_objects; ++id) {
      const std::uint32_t c = st.count[id + 1];
      if (!m.objects[id].interactable || !d.active[id] || carried(d, id)) continue;
      if (static_cast<float>(c) <= kMinVisiblePixels) continue;
      int k = n++;
      while (k > 0 && st.count[order[k - 1] + 1] < c) {
        order[k] = order[k - 1];
        --k;
      }
      order[k] = static_cast<std::uint16_t>(id);
    }
    d.visible.clear();
    for (int k = 0; k < n && k < kMaxVisible; ++k) d.visible.push_back(order[k]);
  }

  const int ps = opt.patch_size;
  obs.patch_size = ps;
  obs.num_visible = static_cast<std::int32_t>(d.visible.size());
  for (int k = 0; k < kMaxVisible; ++k) {
    if (k >= obs.num_visible) {
      // unused slots are zero so that equal observations are equal bytes
      obs.box[k] = Box{0, 0, 0, 0};
      std::memset(obs.patches[k], 0, sizeof obs.patches[k]);
      std::memset(obs.oracle[k], 0, sizeof obs.oracle[k]);
      obs.ids[k] = 0;
      obs.pixels[k] = 0;
      continue;
    }
    const int id = d.visible[k];
    const int v = id + 1;
    obs.ids[k] = static_cast<std::uint16_t>(id);
    obs.pixels[k] = st.count[v];
    std::memset(obs.patches[k], 0, sizeof obs.patches[k]);
    if (st.count[v] > 0) {
      obs.box[k] = Box{st.x0[v], st.y0[v], st.x1[v], st.y1[v]};
      engine::resize_area(r.gray, kImageSize,
                          {st.x0[v], st.y0[v], st.x1[v] - st.x0[v], st.y1[v] - st.y0[v]},
                          obs.patches[k], ps, ps);
    } else {
      obs.box[k] = Box{0, 0, 0, 0};  // listed (Geometric mode) but no pixel on screen
    }
    oracle_features(m, d, id, obs.oracle[k]);
  }
  const Camera c = camera(m, d);
  obs.loc[0] = c.eye.x;
  obs.loc[1] = c.eye.y;
  obs.loc[2] = c.eye.z;
  obs.loc[3] = c.pitch;
  obs.loc[4] = c.yaw;
  obs.loc[5] = 0.0f;  // roll: the agent never rolls
}

void observe(const Model& m, Data& d, Observation& obs) {
  thread_local std::unique_ptr<Renderer> r;
  if (!r || r->model != &m) {
    r = std::make_unique<Renderer>();
    renderer_init(*r, m);
  }
  observe(m, d, *r, obs);
}

}  // namespace kitchen
