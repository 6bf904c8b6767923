// Feeds bytes to the run-checkpoint reader (agent::load_run, behind `train --resume`,
// `slim`, `eval`, `record --policy`), as RUN/checkpoint.bin of a full (stored-replay)
// checkpoint of a tiny run: it must load or throw agent::FormatError with one line, never
// crash, throw anything else or allocate by a count read from the file. Odd first byte:
// byte edits of the reference checkpoint with every section's checksum resealed, so the
// header caps, the state checks, the replay counters and the trailing-byte check are hit.
#include "fuzz/checkpoint_fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const checkpoint_fuzz::Reference& ref = checkpoint_fuzz::reference();
  checkpoint_fuzz::load(checkpoint_fuzz::checkpoint_bytes(data, size, ref.full, ref.full_ends));
  return 0;
}
