#include "kitchen/observation.h"

#include <chrono>
#include <cstring>
#include <stdexcept>

#include "engine/image.h"
#include "kitchen/rules.h"
#include "kitchen/step.h"
#include "kitchen/visibility.h"

namespace kitchen {
namespace {

// Adds the seconds since `t` to *acc (when profiling) and restarts t.
struct Stopwatch {
  ObserveProfile* p;
  std::chrono::steady_clock::time_point t;
  explicit Stopwatch(ObserveProfile* prof) : p(prof) {
    if (p) t = std::chrono::steady_clock::now();
  }
  void lap(double ObserveProfile::*field) {
    if (!p) return;
    const auto now = std::chrono::steady_clock::now();
    p->*field += std::chrono::duration<double>(now - t).count();
    t = now;
  }
};

bool carried(const Data& d, int id) {
  return d.held[id] || held_ancestor(d, id);
}

}  // namespace

void observe(const Model& m, Data& d, Renderer& r, Observation& obs, const ObserveOptions& opt) {
  if (opt.patch_size != kPatchSmall && opt.patch_size != kPatchLarge)
    throw std::invalid_argument("observe: patch size must be 32 or 64");
  Stopwatch sw(opt.profile);
  render_raster(m, d, r);
  sw.lap(&ObserveProfile::raster);
  InstanceStats st;
  render_resolve(r, nullptr, &st, opt.instance_ids);
  sw.lap(&ObserveProfile::resolve);
  engine::resize_area(r.gray, kImageSize, {0, 0, kImageSize, kImageSize}, obs.ego, kEgoSize,
                      kEgoSize);
  sw.lap(&ObserveProfile::ego);

  if (renders_visible(m.cfg.visibility)) {
    const bool by_box = m.cfg.visibility == Visibility::RenderedBox;
    // candidates ordered by (pixels desc, id asc): insertion into a fixed list
    std::uint16_t order[kMaxObjects];
    int n = 0;
    for (int id = 0; id < m.num_objects; ++id) {
      const std::uint32_t c = st.count[id + 1];
      if (!m.objects[id].interactable || !d.active[id] || carried(d, id)) continue;
      const std::uint32_t area = by_box && c > 0
                                     ? static_cast<std::uint32_t>(st.x1[id + 1] - st.x0[id + 1]) *
                                           static_cast<std::uint32_t>(st.y1[id + 1] - st.y0[id + 1])
                                     : c;
      if (static_cast<float>(area) <= kMinVisiblePixels) continue;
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

  sw.lap(&ObserveProfile::visible);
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
  sw.lap(&ObserveProfile::patches);
  if (opt.profile) ++opt.profile->calls;
}

}  // namespace kitchen
