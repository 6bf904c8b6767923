// OUT/metrics.csv: one row per evaluation of a training run, written by the loop and read
// by `loadkit report` (agent/report.h).
//
//   agent::write_file_atomic(path, agent::metrics_header());   // a new run's file
//   agent::append_metrics_row(path, row);                      // after each evaluation
//   agent::truncate_metrics(path, step);                       // a resume drops later rows
//   std::vector<agent::MetricsRow> rows = agent::read_metrics(path);  // runtime_error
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

// Appends one row; throws FormatError when the file cannot be opened.
void append_metrics_row(const std::string& path, const MetricsRow& row);
// Keeps the header and the rows up to `step` (rows written after the last checkpoint by a
// run that was killed are dropped: the resumed run writes them again, identically).
void truncate_metrics(const std::string& path, std::uint64_t step);

// The rows' first six columns (step .. train_successes; the others stay 0), checked: a
// known header, finite numbers, steps increasing, success rates in [0, 1], cumulative
// training counts that never decrease and successes <= episodes. Throws
// std::runtime_error with one line ("PATH is missing", "PATH has an unknown header",
// "malformed row in PATH: ROW").
std::vector<MetricsRow> read_metrics(const std::string& path);

}  // namespace agent
