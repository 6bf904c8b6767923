// fuzz-libs: loadkit_kitchen loadkit_engine loadkit_arena
// Fuzzes the renderer and observation: a task kitchen after reset, then random camera poses
// (any grid cell, even inside furniture, any yaw and pitch), random object states (open
// fractions, sliced/cooked/filled/dirty flags, a held object, small pose offsets) and both
// visibility modes and patch sizes. observe() must not crash, every box must lie inside the
// 300x300 frame, unused slots must be zero, and observing the same state twice must give
// the same bytes.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "kitchen/catalog.h"
#include "kitchen/observation.h"
#include "kitchen/render.h"
#include "kitchen/rules.h"
#include "kitchen/step.h"
#include "kitchen/trace.h"
#include "kitchen/visibility.h"

namespace {

// Object edits per input: enough to touch every object of the largest kitchen (59).
constexpr int kMaxEdits = 64;

[[noreturn]] void fail(const char* what, int k) {
  std::fprintf(stderr, "render: %s (slot %d)\n", what, k);
  std::abort();
}

struct Kit {
  kitchen::Model model;
  kitchen::Renderer renderer;
};

Kit& kit_for(int task, kitchen::Visibility vis) {
  static std::unique_ptr<Kit> kits[kitchen::kNumTasks][2];
  auto& k = kits[task][static_cast<int>(vis)];
  if (!k) {
    k = std::make_unique<Kit>();
    kitchen::KitchenConfig cfg;
    cfg.visibility = vis;
    k->model = kitchen::build_model(static_cast<kitchen::TaskId>(task), cfg);
    kitchen::renderer_init(k->renderer, k->model);
  }
  return *k;
}

void check(const kitchen::Observation& o, int patch) {
  using namespace kitchen;
  if (o.num_visible < 0 || o.num_visible > kMaxVisible) fail("visible count", -1);
  if (o.patch_size != patch) fail("patch size", -1);
  for (int k = 0; k < kMaxVisible; ++k) {
    const Box& b = o.box[k];
    if (k >= o.num_visible) {
      if (b.x0 != 0 || b.y0 != 0 || b.x1 != 0 || b.y1 != 0 || o.pixels[k] != 0)
        fail("unused slot not zero", k);
      for (int i = 0; i < kPatchLarge * kPatchLarge; ++i)
        if (o.patches[k][i] != 0) fail("unused patch not zero", k);
      continue;
    }
    const bool empty = b.x0 == 0 && b.y0 == 0 && b.x1 == 0 && b.y1 == 0;
    if (!empty && (b.x0 < 0 || b.y0 < 0 || b.x1 > kImageSize || b.y1 > kImageSize || b.x0 >= b.x1 ||
                   b.y0 >= b.y1))
      fail("box outside the frame", k);
    if (o.pixels[k] > static_cast<std::uint32_t>(kImageSize * kImageSize)) fail("pixels", k);
    // bytes past the patch_size^2 prefix stay zero
    for (int i = patch * patch; i < kPatchLarge * kPatchLarge; ++i)
      if (o.patches[k][i] != 0) fail("patch tail not zero", k);
  }
  for (float v : o.loc)
    if (!(v == v)) fail("loc NaN", -1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace kitchen;
  FuzzedDataProvider in(data, size);
  const int task = in.ConsumeIntegralInRange<int>(0, kNumTasks - 1);
  const auto vis = in.ConsumeBool() ? Visibility::Rendered : Visibility::Geometric;
  const int patch = in.ConsumeBool() ? kPatchLarge : kPatchSmall;
  Kit& kit = kit_for(task, vis);
  const Model& m = kit.model;
  static Data d;
  reset(m, d, in.ConsumeIntegral<std::uint64_t>());
  d.agent_ix = static_cast<std::int8_t>(in.ConsumeIntegralInRange<int>(0, kGridCells - 1));
  d.agent_iz = static_cast<std::int8_t>(in.ConsumeIntegralInRange<int>(0, kGridCells - 1));
  d.agent_yaw = in.ConsumeIntegralInRange<std::uint8_t>(0, 3);
  d.agent_pitch = in.ConsumeIntegralInRange<std::uint8_t>(0, kNumPitches - 1);
  const int edits = in.ConsumeIntegralInRange<int>(0, kMaxEdits);
  for (int e = 0; e < edits && in.remaining_bytes() > 0; ++e) {
    const int id = in.ConsumeIntegralInRange<int>(0, m.num_objects - 1);
    switch (in.ConsumeIntegralInRange<int>(0, 6)) {
      case 0:
        d.open_fraction[id] = in.ConsumeFloatingPointInRange<float>(0.0f, 1.0f);
        d.open[id] = d.open_fraction[id] > 0.0f;
        break;
      case 1:
        d.sliced[id] = in.ConsumeBool();
        break;
      case 2:
        d.cooked[id] = in.ConsumeBool();
        d.dirty[id] = in.ConsumeBool();
        d.filled[id] = in.ConsumeBool();
        d.toggled[id] = in.ConsumeBool();
        break;
      case 3:  // small offset of a movable object
        if (!(catalog(d.type[id]).flags & kStatic)) {
          d.pose[id].p.x += in.ConsumeFloatingPointInRange<float>(-0.5f, 0.5f);
          d.pose[id].p.y += in.ConsumeFloatingPointInRange<float>(-0.3f, 0.3f);
          d.pose[id].p.z += in.ConsumeFloatingPointInRange<float>(-0.5f, 0.5f);
          refresh_bounds(m, d, id);
        }
        break;
      case 4:  // hold a pickupable object
        if ((catalog(d.type[id]).flags & kPickupable) && d.active[id] && d.held_id == kNone) {
          d.held[id] = 1;
          d.held_id = static_cast<std::uint16_t>(id);
          d.parent[id] = kNone;
        }
        break;
      case 5:
        d.active[id] = in.ConsumeBool() ? 1 : d.active[id];
        break;
      case 6:
        d.broken[id] = in.ConsumeBool();
        break;
    }
  }
  update_containment(m, d);
  if (vis == Visibility::Geometric) refresh_visible_geometric(m, d);
  static Observation a, b;
  ObserveOptions opt;
  opt.patch_size = patch;
  const VisibleList before = d.visible;
  observe(m, d, kit.renderer, a, opt);
  check(a, patch);
  if (vis == Visibility::Geometric && std::memcmp(&before, &d.visible, sizeof before) != 0)
    fail("geometric observe changed d.visible", -1);
  observe(m, d, kit.renderer, b, opt);
  if (observation_hash(a) != observation_hash(b)) fail("observation not deterministic", -1);
  return 0;
}
