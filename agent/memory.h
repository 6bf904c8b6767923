// Experience memory: the paper's replay buffer and its self-imitation (SIL) buffer. Frames are
// stored once, compactly (uint8 pixels), transitions by index. Not to be confused with trace
// re-execution (kitchen/replay.h), which replays recorded actions.
//
//   agent::ExperienceMemory r;
//   agent::memory_init(r, layout, agent::kMainMemoryFrames, agent::kMainMemoryFrames *
//                      agent::kObjectsPerFrameBudget, "replay buffer");  // the only allocation
//   agent::memory_begin(r, first_frame);                        // episode start
//   agent::memory_step(r, type, target, reward, terminal, next_frame);   // every step
//   std::uint64_t seq;
//   if (agent::memory_sample(r, rng, &seq)) {                  // uniform over transitions
//     agent::FrameView s = agent::memory_frame(r, seq), s2 = agent::memory_frame(r, seq + 1);
//     r.act_type[agent::slot(r, seq)], r.reward[...], r.flags[...] & agent::kTerminal;
//   }
//
// Layout: a ring of frame slots (ego pixels, location, action/reward/flags of the
// transition that leaves the frame) and a ring of object records (patch pixels and/or
// oracle features) holding only the objects present in each frame; a frame's next state is
// the following slot. Frames and records are evicted oldest first, so the ring holds at
// most `frames` frames, fewer when the frames average more than the object budget.
// Sequence numbers are monotonic (never reused); slot = seq % frames.
#pragma once

#include <cstdint>

#include "arena/arena.h"
#include "engine/rng.h"
#include "kitchen/observation_contract.h"

namespace agent {

// Paper appendix table: regular replay 150,000 and self-imitation buffer 50,000 transitions.
inline constexpr std::uint32_t kMainMemoryFrames = 150000;
inline constexpr std::uint32_t kSilMemoryFrames = 50000;
// Object records per frame slot, on average (the paper allows up to 20 detections; our
// kitchen shows far fewer per frame). Past it the oldest frames are evicted early and
// ExperienceMemory::evicted_early counts them, so a crowded run holds fewer than `frames` frames.
inline constexpr std::uint32_t kObjectsPerFrameBudget = 10;
// A frame's location and per-object oracle widths: the kitchen's observation contract.
inline constexpr int kLocFloats = kitchen::kLocSize;
inline constexpr int kOracleFloats = kitchen::kOracleFeatures;

// What a frame holds; pointers are views (into an observation or into memory storage).
struct FrameView {
  const std::uint8_t* ego = nullptr;      // [ego_bytes]
  const float* loc = nullptr;             // [kLocFloats]
  int count = 0;                          // objects present, <= max_objects
  const std::uint8_t* patches = nullptr;  // [count, patch_bytes] (record stride in memory)
  const float* oracle = nullptr;          // [count, kOracleFloats]
  int patch_stride = 0;                   // bytes between consecutive patches
  int oracle_stride = 0;                  // bytes between consecutive oracle rows
};

// Written to run checkpoints as raw bytes, so it has no implicit padding (the padding
// after `oracle` was indeterminate and made resume fail under ASan).
struct MemoryLayout {
  int ego_bytes = kitchen::kEgoSize * kitchen::kEgoSize;
  int patch_bytes = 32 * 32;  // 0 when the agent does not see pixels of objects
  // 1: store the kOracleFloats ground-truth features per object. A byte, not a bool: it is
  // read back from files, and a bool holding any other byte value is undefined behaviour.
  std::uint8_t oracle = 0;
  std::uint8_t reserved[3] = {};
  int max_objects = kitchen::kMaxVisible;
};
static_assert(sizeof(MemoryLayout) == 16, "MemoryLayout must stay free of implicit padding");
inline bool operator==(const MemoryLayout& a, const MemoryLayout& b) {
  return a.ego_bytes == b.ego_bytes && a.patch_bytes == b.patch_bytes && a.oracle == b.oracle &&
         a.max_objects == b.max_objects;
}

enum : std::uint8_t {
  kValid = 1,     // the frame has a recorded transition to the next slot
  kTerminal = 2,  // that transition ended the episode with success (no bootstrap)
};

struct ExperienceMemory {
  MemoryLayout layout;
  int record_bytes = 0;  // patch_bytes + kOracleFloats floats when oracle
  std::uint32_t frames = 0;
  std::uint64_t records = 0;
  arena::Arena mem;
  // per frame slot
  std::uint8_t* ego = nullptr;         // [frames, ego_bytes]
  float* loc = nullptr;                // [frames, kLocFloats]
  std::uint64_t* obj_start = nullptr;  // [frames] monotonic record index
  std::uint8_t* obj_count = nullptr;   // [frames]
  std::uint8_t* act_type = nullptr;    // [frames] kitchen::ActionType of the transition
  std::uint8_t* act_target = nullptr;  // [frames]
  float* reward = nullptr;             // [frames]
  std::uint8_t* flags = nullptr;       // [frames] kValid | kTerminal
  std::uint8_t* objs = nullptr;        // [records, record_bytes]
  // counters (plain data; checkpointed with the live contents)
  std::uint64_t head = 0, tail = 0;  // frames [tail, head) are live
  std::uint64_t obj_head = 0;        // next free record (monotonic)
  std::uint64_t valid = 0;           // live frames with kValid
  std::uint64_t evicted_early = 0;   // frames evicted for lack of object records
};

void memory_init(ExperienceMemory& r, const MemoryLayout& layout, std::uint32_t frames,
                 std::uint64_t records, const char* name);
void memory_clear(ExperienceMemory& r);
inline std::uint32_t slot(const ExperienceMemory& r, std::uint64_t seq) {
  return static_cast<std::uint32_t>(seq % r.frames);
}
inline std::uint64_t live_frames(const ExperienceMemory& r) {
  return r.head - r.tail;
}

// Starts an episode with its first frame (returns its seq).
std::uint64_t memory_begin(ExperienceMemory& r, const FrameView& first);
// Records the transition from the last frame with (type, target, reward, terminal) and
// appends the next frame (returns its seq). Truncation is not terminal.
std::uint64_t memory_step(ExperienceMemory& r, std::uint8_t type, std::uint8_t target, float reward,
                          bool terminal, const FrameView& next);
// Uniform over valid transitions (rejection over live frames); false when there is none.
bool memory_sample(const ExperienceMemory& r, engine::Rng& rng, std::uint64_t* seq);
// A view of a live frame's storage.
FrameView memory_frame(const ExperienceMemory& r, std::uint64_t seq);
// Appends frames [from, src.head) of src (one episode, its last frame without transition)
// to dst as an episode; frames older than src.tail are skipped.
void memory_copy_episode(const ExperienceMemory& src, std::uint64_t from, ExperienceMemory& dst);

// The discounted return from transition `seq` to the success that ends its episode:
// sum_m gamma^m reward[seq + m] up to and including the kTerminal transition. False (ret
// untouched) when the episode's recorded transitions stop first (truncated, or still open),
// so the return is only defined for episodes that succeeded - those of the SIL buffer.
bool memory_return_to_success(const ExperienceMemory& r, std::uint64_t seq, float gamma,
                              float* ret);

// Checkpointing of the live contents (counters + live slots + live records).
class Writer;
class Reader;
void memory_save(const ExperienceMemory& r, Writer& w);
void memory_load(ExperienceMemory& r, Reader& rd);  // r must be initialized with the same layout
// Reads one memory section as memory_save wrote it without keeping it (no buffer is sized
// from the file): what a reader that only verifies the checksums and the end of a
// checkpoint uses. FormatError when the counters cannot be this format's.
void memory_skip(Reader& rd);
std::uint64_t memory_hash(const ExperienceMemory& r);  // hash of the live contents

}  // namespace agent
