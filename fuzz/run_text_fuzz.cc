// fuzz-libs: loadkit_agent loadkit_kitchen loadkit_nets loadkit_engine loadkit_arena
// Feeds arbitrary text to the run directory's text readers (agent/run_text.h and
// agent/metrics.h), which
// `train --resume`, `slim` and `report` use: first byte even, config.txt; odd, metrics.csv.
// They must accept or throw agent::FormatError with one line, never crash or throw anything
// else. What they accept holds what the header promises: unique keys; rows whose steps
// increase and whose success rates lie in [0, 1].
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include "agent/metrics.h"
#include "agent/run_text.h"
#include "agent/serialize.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if ((data[0] & 1) == 0) {
      const std::vector<agent::ConfigEntry> cfg = agent::parse_config_text("config.txt", text);
      std::set<std::string> keys;
      for (const agent::ConfigEntry& e : cfg)
        if (!keys.insert(e.key).second) std::abort();
    } else {
      const std::vector<agent::MetricsRow> rows =
          agent::parse_metrics("metrics.csv", text, (data[0] & 2) != 0);
      for (std::size_t k = 0; k < rows.size(); ++k) {
        const agent::MetricsRow& r = rows[k];
        if (!(r.eval_success >= 0 && r.eval_success <= 1)) std::abort();
        if (k > 0 && r.step <= rows[k - 1].step) std::abort();
        if (r.train_successes > r.train_episodes) std::abort();
      }
    }
  } catch (const agent::FormatError& e) {
    const std::string msg = e.what();
    if (msg.empty() || msg.find('\n') != std::string::npos) std::abort();
  }
  return 0;
}
