// fuzz-libs: loadkit_agent loadkit_kitchen loadkit_nets loadkit_engine loadkit_arena
// Feeds arbitrary text to the readers of what a user gives `loadkit sweep` (agent/
// sweep_manifest.h): first byte 0 mod 3, a manifest.tsv (parse_manifest, behind sweep run,
// cell, status, slurm and report); 1, a --seeds list (parse_seed_list); 2, a --tasks or
// --agents list (parse_name_list). Each must accept or throw agent::SweepError with one
// line, never crash or throw anything else. What they accept holds what the header
// promises: a manifest writes back to exactly its input (every field canonical) and lists
// at most kMaxSweepCells cells with unique run directories; a seed list ascends without
// repeats and holds at most kMaxSweepCells seeds; a name list has no empty or repeated name.
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include "agent/sweep_manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0: {
        const std::vector<agent::SweepCell> cells = agent::parse_manifest(text, "manifest.tsv");
        if (cells.empty() || cells.size() > agent::kMaxSweepCells) std::abort();
        if (agent::manifest_text(cells) != text) std::abort();
        std::set<std::string> dirs;
        for (const agent::SweepCell& c : cells)
          if (!dirs.insert(c.run_dir).second) std::abort();
        break;
      }
      case 1: {
        const std::vector<std::uint64_t> seeds = agent::parse_seed_list(text);
        if (seeds.empty() || seeds.size() > agent::kMaxSweepCells) std::abort();
        for (std::size_t k = 1; k < seeds.size(); ++k)
          if (seeds[k] <= seeds[k - 1]) std::abort();
        break;
      }
      default: {
        const std::vector<std::string> names = agent::parse_name_list(text, "task");
        std::set<std::string> seen;
        for (const std::string& n : names)
          if (n.empty() || !seen.insert(n).second) std::abort();
        break;
      }
    }
  } catch (const agent::SweepError& e) {
    const std::string msg = e.what();
    if (msg.empty() || msg.find('\n') != std::string::npos) std::abort();
  }
  return 0;
}
