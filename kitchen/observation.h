// The agent's observation: what LOAD sees each step, in fixed buffers.
//
//   kitchen::Renderer r;  kitchen::renderer_init(r, m);        // once
//   kitchen::Observation obs;                                   // ~100 KB, plain data
//   kitchen::observe(m, d, r, obs);                             // renders; never allocates
//   obs.ego;                                  // 84x84 gray, area-downsampled frame
//   obs.num_visible; obs.box[k]; obs.patch(k) // per visible object, d.visible order
//   obs.loc;                                  // (x, y, z, pitch, yaw, roll)
//   obs.oracle[k];                            // the 14 ground-truth features (baseline only)
//
// Visible objects (Visibility::Rendered): interactable, active, not held or carried, and
// more than kMinVisiblePixels pixels of the 300x300 instance buffer; ordered by pixel count
// descending, then object id ascending; at most kMaxVisible. observe() writes that list to
// d.visible, which the interaction actions index. In Visibility::Geometric mode d.visible
// is the kitchen's and observe() only fills the patches in its order.
// `ids` and `pixels` are for tests and the oracle baseline, never fed to the agent.
#pragma once

#include <cstdint>

#include "kitchen/data.h"
#include "kitchen/model.h"
#include "kitchen/observation_contract.h"
#include "kitchen/render.h"

namespace kitchen {

// kEgoSize, kLocSize, kMaxVisible, kOracleFeatures: kitchen/observation_contract.h.
inline constexpr int kPatchSmall = 32;  // the paper's default object patch
inline constexpr int kPatchLarge = 64;  // the paper's option for slice/salad tasks

struct Box {
  std::int16_t x0, y0, x1, y1;  // pixel rectangle in the 300x300 frame, x1/y1 exclusive
};

struct Observation {
  std::uint8_t ego[kEgoSize * kEgoSize];
  std::int32_t num_visible;
  std::int32_t patch_size;  // kPatchSmall or kPatchLarge
  Box box[kMaxVisible];
  // patch k: patch_size^2 bytes, row-major, at patches[k] (buffer sized for 64x64)
  std::uint8_t patches[kMaxVisible][kPatchLarge * kPatchLarge];
  float loc[kLocSize];
  float oracle[kMaxVisible][kOracleFeatures];
  std::uint16_t ids[kMaxVisible];     // object ids (tests / oracle only)
  std::uint32_t pixels[kMaxVisible];  // instance-buffer pixel counts (tests only)

  const std::uint8_t* patch(int k) const { return patches[k]; }
};

// Seconds spent per stage, accumulated over calls (for `loadkit bench render`).
struct ObserveProfile {
  double raster = 0;   // clear + draw every object
  double resolve = 0;  // tags -> gray + instance ids
  double ego = 0;      // 300x300 -> 84x84
  double visible = 0;  // instance statistics, visible list, boxes
  double patches = 0;  // crops + resizes, oracle features, loc
  long calls = 0;
};

struct ObserveOptions {
  int patch_size = kPatchSmall;       // kPatchSmall or kPatchLarge; others throw
  ObserveProfile* profile = nullptr;  // when set, stage times are added to it
  // Also fill the renderer's per-pixel instance buffer (r.ids). Off by default: the
  // observation needs only per-object counts and boxes, and the buffer costs ~10% of a frame.
  bool instance_ids = false;
};

// Renders d and fills obs (see the header comment). Throws std::invalid_argument for a bad
// patch size. In Rendered mode it also rewrites d.visible.
void observe(const Model& m, Data& d, Renderer& r, Observation& obs,
             const ObserveOptions& opt = {});

}  // namespace kitchen
