// The text files of a run directory, read strictly: config.txt ("key value" lines) and
// metrics.csv (one row per evaluation). `train --resume`, `slim` and `report` read them
// through here, so a damaged file is refused the same way everywhere.
//
//   std::vector<agent::ConfigEntry> cfg = agent::read_config_text("runs/x/config.txt");
//   for (const agent::ConfigEntry& e : cfg) e.key, e.value, e.line;
//   std::vector<agent::MetricsRow> rows = agent::read_metrics_csv("runs/x/metrics.csv");
//   rows[k].step, rows[k].success, rows[k].text;   // text: the row as written
//
// Refusals throw agent::FormatError with one line naming the file, the line and the field
// ("runs/x/metrics.csv:4: field 'eval_success': 1.5 is not in [0, 1]"). What is refused in
// both files: a file that is not a regular file (a symlink to /dev/zero, a FIFO) or is
// over its cap, NUL bytes, invalid UTF-8, a line over kMaxTextLineBytes, a last line
// without its newline (a truncated write). config.txt: a line that is not "key value",
// a duplicate key, an unknown task, agent or preset, an integer setting that is not a
// decimal number or overflows 64 bits, a non-finite float setting, a learning rate <= 0.
// Unknown keys are kept (a newer build may add settings). metrics.csv: a header that does
// not begin with kMetricsColumns, a row with another number of fields than the header, a
// field that is not a finite number, a step that is not a positive integer above the
// previous row's, a success rate outside [0, 1], counts that are negative, fractional,
// decreasing or (successes) above the episodes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace agent {

// config.txt is ~400 bytes; the cap leaves room for any number of future settings.
inline constexpr std::uint64_t kMaxConfigTextBytes = 64u << 10;
// A metrics.csv row is ~110 bytes: 256 MiB is two million evaluations, far past any run.
inline constexpr std::uint64_t kMaxMetricsCsvBytes = 256ull << 20;
// The longest line either file can hold; longer lines are refused, not read.
inline constexpr std::size_t kMaxTextLineBytes = 4096;
// The columns every metrics.csv begins with (the writer may add more after them).
inline constexpr const char* kMetricsColumns =
    "step,eval_success,eval_return,eval_episodes,train_episodes,train_successes";

struct ConfigEntry {
  std::string key, value;
  int line = 0;  // 1-based
};

struct MetricsRow {
  std::uint64_t step = 0;
  double success = 0, ret = 0;
  std::uint64_t eval_episodes = 0, train_episodes = 0, train_successes = 0;
  std::string text;  // the row as written, without its newline
  int line = 0;      // 1-based
};

struct MetricsCsv {
  std::string header;  // the first line
  std::vector<MetricsRow> rows;
};

// Splits checked text into lines (NUL, UTF-8, line length and the final newline checked;
// an empty text has no lines).
std::vector<std::string> checked_lines(const std::string& path, const std::string& text);

std::vector<ConfigEntry> parse_config_text(const std::string& path, const std::string& text);
std::vector<ConfigEntry> read_config_text(const std::string& path);
// The value of `key` (nullptr when absent).
const ConfigEntry* find_config(const std::vector<ConfigEntry>& cfg, const std::string& key);

// header_exact: when not empty, the header must be exactly this line (a run that appends
// rows needs its own columns); otherwise it must begin with kMetricsColumns.
MetricsCsv parse_metrics_csv(const std::string& path, const std::string& text,
                             const std::string& header_exact = "");
MetricsCsv read_metrics_csv(const std::string& path, const std::string& header_exact = "");

// Strict decimal parsing (no sign, no spaces, no overflow; finite for doubles).
bool parse_u64(const std::string& s, std::uint64_t* out);
bool parse_finite(const std::string& s, double* out);

}  // namespace agent
