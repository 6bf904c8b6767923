// Slim run checkpoints: checkpoint.bin without the replay and SIL buffers' contents (~15 MB for
// `compact` against ~3 GB), which resuming rebuilds by re-simulating the run's training
// episodes from episodes.bin and checks against a summary kept in the checkpoint.
//
//   agent::SlimResult s = agent::slim_checkpoint("runs/x", "keep/x");
//   agent::resume("keep/x");   // agent/train.h: rebuilds the experience memory, then continues
#pragma once

#include <cstdint>
#include <string>

#include "agent/run_checkpoint.h"

namespace agent {

// Before leaving the contents out, slim_checkpoint rebuilds them once and compares, so a
// log that cannot rebuild them is refused here, not at resume. out_dir receives
// checkpoint.bin, config.txt, and metrics.csv and episodes.bin cut at the checkpoint;
// out_dir == run_dir replaces the checkpoint in place. Throws FormatError (one line).
struct SlimResult {
  std::uint64_t step = 0;      // env steps of the checkpoint
  std::uint64_t episodes = 0;  // log records it counts (training and evaluation)
  std::uint64_t full_bytes = 0, slim_bytes = 0;
  double rebuild_seconds = 0;  // the check's re-simulation
  std::string log_note;        // what the copy of the log left out, one line ("" when nothing)
};
SlimResult slim_checkpoint(const std::string& run_dir, const std::string& out_dir);

// --- internal to agent/: the rebuild, also used when a slim checkpoint is loaded ---

struct ExperienceMemory;

// Re-simulates the run's training episodes from its log (records before
// logged_episodes; evaluation records never touch the memory), then the open episode,
// pushing each buffer's frames from its summary's oldest frame on, as the loop pushed
// them. Each episode must end at its last action in its recorded state, so a log that is
// not this run's stops at the first episode that differs (FormatError); the caller
// compares the buffers with the summaries (matches). Leaves run.env at the open episode's
// last step. Returns the seconds it took.
double rebuild_memories(Run& run, const std::string& log_path, const OpenEpisode& open,
                        const MemorySummary& main_sum, const MemorySummary& sil_sum);
bool matches(const ExperienceMemory& r, const MemorySummary& sum);

}  // namespace agent
