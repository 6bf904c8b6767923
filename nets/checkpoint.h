// Checkpoints: parameters, Adam state, step counters and RNG states in one versioned,
// checksummed binary file, stamped with the build fingerprint.
//
//   nets::CheckpointView v;
//   v.config_hash = nets::hash_config(model.cfg);
//   v.sets.push_back({"online", &model.params, &adam});
//   v.sets.push_back({"target", &target.params, nullptr});   // no optimizer state
//   v.rngs.push_back(&learner_rng);
//   v.counters = {env_steps, updates, episodes};
//   nets::save_checkpoint("run/ckpt.bin", v);    // writes run/ckpt.bin.tmp, then renames
//   nets::load_checkpoint("run/ckpt.bin", v);    // same view shape; throws CheckpointError
//
// Layout (little-endian): Header, then per set {SetHeader, w[total], m[total], v[total]},
// then per RNG its 4 x u64 state, then the XXH64 of every preceding byte. A file that is
// truncated, corrupted, from another binary (fingerprint), of another architecture
// (config hash or tensor layout) or of another view shape is refused with a one-line
// message and the destination is left untouched.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "arena/fixed_vector.h"
#include "engine/rng.h"
#include "nets/params.h"

namespace nets {

// Parameter sets / RNGs per checkpoint: online + target + aux heads fit in 8; past it
// push_back throws arena::CapacityError.
inline constexpr std::size_t kMaxCheckpointSets = 8;
inline constexpr std::size_t kMaxCheckpointRngs = 8;
inline constexpr std::uint32_t kCheckpointVersion = 1;

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CheckpointSet {
  const char* name;
  Params* params;
  AdamState* adam;  // nullptr: no optimizer moments stored for this set
};

struct CheckpointCounters {
  std::uint64_t env_steps = 0, updates = 0, episodes = 0;
};

struct CheckpointView {
  std::uint64_t config_hash = 0;
  arena::FixedVector<CheckpointSet, kMaxCheckpointSets> sets;
  arena::FixedVector<engine::Rng*, kMaxCheckpointRngs> rngs;
  CheckpointCounters counters;
};

void save_checkpoint(const std::string& path, const CheckpointView& v);
// Validates the whole file before writing anything into v.
void load_checkpoint(const std::string& path, CheckpointView& v);

}  // namespace nets
