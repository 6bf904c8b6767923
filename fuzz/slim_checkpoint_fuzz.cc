// Feeds bytes to the run-checkpoint reader as a slim checkpoint (no replay contents, two
// summaries; agent/slim_checkpoint.h) beside the reference run's episode log, so a load
// rebuilds the replay from the log and checks it against the summaries: it must load or
// throw agent::FormatError with one line, never crash or throw anything else. Odd first
// byte: byte edits of the reference slim checkpoint, sections resealed.
#include "fuzz/checkpoint_fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const checkpoint_fuzz::Reference& ref = checkpoint_fuzz::reference();
  checkpoint_fuzz::load(checkpoint_fuzz::checkpoint_bytes(data, size, ref.slim, ref.slim_ends));
  return 0;
}
