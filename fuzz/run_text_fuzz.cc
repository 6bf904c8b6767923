// fuzz-libs: loadkit_agent loadkit_kitchen loadkit_nets loadkit_engine loadkit_arena
// Feeds arbitrary text to the run directory's text readers (agent/run_text.h,
// agent/metrics.h and agent/run_summary.h), which `train --resume`, `slim` and `report` use:
// first byte odd, metrics.csv; even, config.txt, or summary.txt when its bit 2 is set. They
// must accept or throw agent::FormatError with one line, never crash or throw anything else.
// What they accept holds what the header promises: unique keys; rows whose steps increase
// and whose success rates lie in [0, 1]; a summary whose final success is at most its
// maximum, at most 1, and whose counts and weights survive writing it again.
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include "agent/metrics.h"
#include "agent/run_summary.h"
#include "agent/run_text.h"
#include "agent/serialize.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if ((data[0] & 5) == 4) {
      const agent::RunSummary s = agent::parse_summary("summary.txt", text);
      if (!(s.final_eval_success <= s.max_eval_success && s.max_eval_success <= 1)) std::abort();
      const agent::RunSummary again = agent::parse_summary("summary.txt", agent::summary_text(s));
      if (again.seed != s.seed || again.steps != s.steps || again.episodes != s.episodes ||
          again.updates != s.updates || again.weights != s.weights)
        std::abort();
    } else if ((data[0] & 1) == 0) {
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
