// The run checkpoint, OUT/checkpoint.bin: everything a run needs to continue to the bit -
// its configuration (the header: magic, version, build fingerprint, LK_TRAIN_CONFIG),
// the learner, the loop state, the kitchen Data, the open episode of the log, and the
// replay and SIL buffers' contents or a slim checkpoint's summary of them
// (agent/slim_checkpoint.h). Versioned, fingerprinted, checksummed per section, written to .tmp and
// renamed.
//
//   agent::Reader r("runs/x/checkpoint.bin");
//   agent::TrainConfig c = agent::read_run_header(r);     // FormatError: one line
//   agent::CheckpointLearner p = agent::read_checkpoint_learner("runs/x/checkpoint.bin");
//   int a = agent::act(*p.learner, frame, 0.1f, rng);    // the trained online network
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "agent/episode_log.h"
#include "agent/learner.h"
#include "agent/train_config.h"
#include "kitchen/trace.h"

namespace agent {

class Reader;  // agent/serialize.h
class Writer;

// 2: the learner section records whether a COBRA head follows (version 1 had no such byte)
// 3: the episode log's record count and open training episode follow the kitchen Data
// 4: lr and target_tau in the header; 5: q_init; 6: model_temperature
// 7: sil_return_bound (a version-6 checkpoint reads as false, the only setting it had)
// 8: the experience memory is stored, or left out and rebuilt from episodes.bin (a slim checkpoint)
// 9: the protocol's name after the preset (an older checkpoint reads as protocol_of)
// 10: visibility after the patch (an older checkpoint reads as "rendered", the only mode it had)
// 11: layout after the visibility (an older checkpoint reads as layout 1, the only one it had)
// 12: epsilon_from_first_success after the schedule, and the loop state's first_success_step
//     (an older checkpoint reads as off and 0: its schedule ran from step 0)
// 13: td_target_bound after sil_return_bound (an older checkpoint reads as off)
inline constexpr std::uint32_t kRunVersion = 13;
inline constexpr std::uint32_t kOldestRunVersion = 6;
// What a checkpoint may ask for, checked before anything is allocated from it (a forged
// header would otherwise size the buffers by its numbers): buffer capacities up to 4x the
// paper's 150,000 / 50,000 frames (about 10 GB of experience memory with the paper's images),
// budgets up to 10^10 env steps (20,000 times the paper's 500K). Past them a checkpoint is refused.
inline constexpr std::uint32_t kMaxCheckpointReplayFrames = 600000;
inline constexpr std::uint32_t kMaxCheckpointSilFrames = 200000;
inline constexpr std::uint64_t kMaxCheckpointSteps = 10000000000ull;

// Writes the header section (LK_TRAIN_CONFIG at kRunVersion).
void write_run_header(const TrainConfig& c, Writer& w);
// Reads the header section of a run checkpoint and leaves `r` at the learner section;
// throws FormatError with one line (not a checkpoint, a version outside
// kOldestRunVersion..kRunVersion, another build, a malformed field). `version` receives
// the file's version.
TrainConfig read_run_header(Reader& r, std::uint32_t* version = nullptr);

// A checkpoint's configuration and trained learner: what `loadkit eval`, `record --policy`,
// `explain` and the probe act or encode with. The rest of the file is read too, without
// keeping it, so every section checksum is verified and trailing bytes are refused, as
// `train --resume` refuses them (FormatError, one line naming the file).
struct CheckpointLearner {
  TrainConfig cfg;
  std::unique_ptr<Learner> learner;      // agent/run.h make_learner, then the saved weights
  std::uint64_t first_success_step = 0;  // the loop state's (0: no training success yet)
};
CheckpointLearner read_checkpoint_learner(const std::string& checkpoint);

// --- internal to agent/: a whole Run (agent/run.h) to and from the file ---

struct Run;

// How a checkpoint holds the replay and SIL buffers: their contents (~3 GB at 150,000
// frames), or only a summary of them, which resuming checks after re-simulating the run's
// training episodes from episodes.bin through the loop's pushes (a slim checkpoint).
enum class MemoryStorage : std::uint8_t { Stored = 0, Rebuilt = 1 };

// A slim checkpoint's account of one buffer: where its oldest live frame comes from, so a
// rebuild starts there (frame `frame` of the episode in log record `record`, pushed at
// seq `tail` with its objects from record index `obj_begin`), and what the rebuilt buffer
// must match (the hash of its counters and live contents, and the counter the hash leaves
// out). Starting at the oldest live frame, not at step 0, lets a log that begins later
// than the run (a run resumed without its log) rebuild as long as it covers the buffers.
struct MemorySummary {
  std::uint64_t hash = 0;
  std::uint64_t evicted_early = 0;
  std::uint64_t tail = 0, obj_begin = 0;
  std::uint64_t record = 0;  // a log record index, kOpenRecord or kNoFrames
  std::uint64_t frame = 0;   // 0: the frame after the episode's reset; k: after action k
};
static_assert(sizeof(MemorySummary) == 48, "MemorySummary is saved as bytes");
inline constexpr std::uint64_t kOpenRecord = ~0ull - 1;  // the open training episode
inline constexpr std::uint64_t kNoFrames = ~0ull;        // an empty buffer

// Writes the run at its state to `path` (tmp + rename). sums: the two buffers' summaries
// when storage is Rebuilt (else unused).
void write_checkpoint(const Run& run, const OpenEpisode& open, MemoryStorage storage,
                      const std::string& path, const MemorySummary* sums = nullptr);
// Checkpoints the run at its current step into OUT/checkpoint.bin (nothing without OUT).
// The episode log's record count goes into the state first: a resume truncates the log to
// it, so the two must be written together or the resumed log repeats or drops records.
void checkpoint_at_current_step(Run& run);

// A run directory's checkpoint, loaded into `run`; a slim checkpoint's experience memory is rebuilt
// from the directory's episodes.bin and checked against the checkpoint's summaries.
struct LoadedRun {
  OpenEpisode open;
  MemoryStorage storage = MemoryStorage::Stored;
  MemorySummary sums[2];       // read from a slim checkpoint
  double rebuild_seconds = 0;  // 0 unless rebuilt
};
// Reads run_dir/checkpoint.bin whole into `run` (progress: the rebuild's line on stderr).
void load_run(Run& run, const std::string& run_dir, bool progress, LoadedRun& out);

}  // namespace agent
