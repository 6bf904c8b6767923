// OUT/metrics.csv: one row per evaluation of a training run, written by the loop and read
// by `loadkit report` (agent/report.h).
//
//   agent::write_file_atomic(path, agent::metrics_header());   // a new run's file
//   agent::append_metrics_row(path, row);                      // after each evaluation
//   agent::truncate_metrics(path, step);                       // a resume drops later rows
//   std::vector<agent::MetricsRow> rows = agent::read_metrics(path);  // FormatError
//
// Every reader checks the whole file first (agent/run_text.h: a regular file under
// kMaxMetricsBytes, no NUL, UTF-8, lines under kMaxTextLineBytes, a final newline) and
// every row (parse_metrics), and refuses in one line naming the file, the line and the
// field, so a resume or slim never appends to or copies a damaged file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace agent {

struct MetricsRow {
  std::uint64_t step = 0;
  double eval_success = 0, eval_return = 0;
  std::uint64_t eval_episodes = 0, train_episodes = 0, train_successes = 0, updates = 0;
  double epsilon = 0, td_loss = 0, aux_loss = 0, steps_per_sec = 0;
};

std::string metrics_header();
std::string format_row(const MetricsRow& r);

// A metrics.csv row is ~110 bytes: 256 MiB is two million evaluations, far past any run.
inline constexpr std::uint64_t kMaxMetricsBytes = 256ull << 20;
// The columns every metrics.csv begins with (older files may have fewer after them).
inline constexpr const char* kMetricsColumns =
    "step,eval_success,eval_return,eval_episodes,train_episodes,train_successes";

// Appends one row; throws FormatError when the file cannot be opened.
void append_metrics_row(const std::string& path, const MetricsRow& row);
// Keeps the header and the rows up to `step` (rows written after the last checkpoint by a
// run that was killed are dropped: the resumed run writes them again, identically). The
// file must be one this build writes (header exactly metrics_header()) and every row valid.
void truncate_metrics(const std::string& path, std::uint64_t step);
// truncate_metrics into another file (a slim copy's run directory), written atomically.
void copy_metrics(const std::string& from, const std::string& to, std::uint64_t step);

// The rows' first six columns (step .. train_successes; the others stay 0), checked: a
// header that begins with kMetricsColumns (exactly metrics_header() when `exact_header`),
// as many fields per row as the header, every field a finite decimal number, steps and
// counts non-negative integers, steps increasing, success rates in [0, 1], cumulative
// training counts that never decrease and successes <= episodes. Throws FormatError with
// one line ("PATH:LINE: field 'eval_success': 1.5 is not in [0, 1] (row: ...)").
// lines: when not null, receives the rows as written (without newlines).
std::vector<MetricsRow> parse_metrics(const std::string& path, const std::string& text,
                                      bool exact_header = false,
                                      std::vector<std::string>* lines = nullptr);
std::vector<MetricsRow> read_metrics(const std::string& path);

}  // namespace agent
