// The observation contract: the sizes of what the agent sees, defined once.
//
//   float f[kitchen::kOracleFeatures];
//   kitchen::oracle_features(m, d, id, f);                  // kitchen/visibility.h
//   f[kitchen::oracle::kCooked] ...                         // named feature indices
//   nets::ModelConfig c = agent::net_config("compact");     // shapes taken from here
//
// kitchen/observation.h lays the Observation out with these numbers, agent/memory.h stores
// frames with them and agent/ builds every network's input shapes from them
// (agent/train_config.h net_config); agent::Learner refuses a network configuration that
// disagrees (std::invalid_argument naming the field). nets/ does not include kitchen/:
// its ModelConfig carries the numbers as plain fields.
#pragma once

#include "kitchen/catalog.h"

namespace kitchen {

inline constexpr int kEgoSize = 84;  // the paper's 84x84 egocentric input
inline constexpr int kLocSize = 6;   // x, y, z, pitch, yaw, roll
// Visible objects offered to the agent per step (the paper: up to 20); extra ones are dropped
// in the documented order (docs/kitchen.md "Visibility").
inline constexpr int kMaxVisible = 20;

// Per-object ground-truth features (the paper's 14), in this order; encoding in visibility.h
// oracle_features and docs/kitchen.md "Oracle features".
namespace oracle {
enum Feature : int {
  kCategory = 0,  // ObjectType value
  kInsideOf,      // 1 if resting on/in a receptacle
  kContains,      // 1 if some object rests on/in it
  kDistance,      // m, eye to the nearest point of its bounds
  kVisible,       // 1 if in d.visible
  kToggled,
  kBroken,
  kFilledWithLiquid,
  kDirty,
  kCooked,
  kSliced,
  kOpen,
  kPickedUp,
  kTemperature,  // -1 Cold, 0 RoomTemp, +1 Hot
  kCount
};
}  // namespace oracle
inline constexpr int kOracleFeatures = oracle::kCount;

// Values the category feature takes: one per object type.
inline constexpr int kObjectCategories = kNumObjectTypes;
// Width of the one-hot table the oracle encoder reads the category through: the object types
// rounded up to 32, kept fixed so that adding a type does not change the oracle networks'
// parameter count (and with it every oracle run's weights).
inline constexpr int kOracleCategorySlots = 32;
static_assert(kObjectCategories <= kOracleCategorySlots,
              "the oracle encoder's one-hot category table must hold every object type");

}  // namespace kitchen
