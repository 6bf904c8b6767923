// Writing and reading metrics.csv (see metrics.h).
#include "agent/metrics.h"

#include <cstdio>

#include "agent/run_text.h"
#include "agent/serialize.h"

namespace agent {

std::string metrics_header() {
  return "step,eval_success,eval_return,eval_episodes,train_episodes,train_successes,updates,"
         "epsilon,td_loss,aux_loss,steps_per_sec\n";
}

std::string format_row(const MetricsRow& r) {
  char b[512];
  std::snprintf(b, sizeof b, "%llu,%.6f,%.6f,%llu,%llu,%llu,%llu,%.6f,%.9g,%.9g,%.1f\n",
                static_cast<unsigned long long>(r.step), r.eval_success, r.eval_return,
                static_cast<unsigned long long>(r.eval_episodes),
                static_cast<unsigned long long>(r.train_episodes),
                static_cast<unsigned long long>(r.train_successes),
                static_cast<unsigned long long>(r.updates), r.epsilon, r.td_loss, r.aux_loss,
                r.steps_per_sec);
  return b;
}

void append_metrics_row(const std::string& path, const MetricsRow& row) {
  std::FILE* f = std::fopen(path.c_str(), "ab");
  if (f == nullptr) throw FormatError("cannot append to " + path);
  const std::string line = format_row(row);
  std::fwrite(line.data(), 1, line.size(), f);
  std::fclose(f);
}

namespace {

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == ',')
      out.emplace_back();
    else
      out.back().push_back(c);
  }
  return out;
}

}  // namespace

std::vector<MetricsRow> parse_metrics(const std::string& path, const std::string& text,
                                      bool exact_header, std::vector<std::string>* lines_out) {
  const std::vector<std::string> lines = checked_lines(path, text);
  const auto refuse = [&](int line, const std::string& why) {
    std::string msg = path + ":" + std::to_string(line) + ": " + why;
    if (line >= 2 && lines[line - 1].size() <= 200) msg += " (row: " + lines[line - 1] + ")";
    throw FormatError(msg);
  };
  if (lines.empty()) throw FormatError(path + ":1: no header (empty file)");
  std::string want = metrics_header();
  want.pop_back();  // its newline
  if (exact_header ? lines[0] != want : lines[0].rfind(kMetricsColumns, 0) != 0)
    throw FormatError(path + ":1: unknown header (expected " +
                      (exact_header ? want : std::string(kMetricsColumns) + ",...") + ")");
  const std::vector<std::string> names = split_commas(lines[0]);
  std::vector<MetricsRow> rows;
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const int line = static_cast<int>(k + 1);
    const std::vector<std::string> f = split_commas(lines[k]);
    if (f.size() != names.size())
      refuse(line,
             std::to_string(f.size()) + " fields, the header has " + std::to_string(names.size()));
    for (std::size_t i = 0; i < f.size(); ++i) {
      double x;
      if (!parse_finite(f[i], &x))
        refuse(line, "field '" + names[i] + "': '" + f[i] + "' is not a finite number");
    }
    MetricsRow r;
    const auto count = [&](std::size_t i, std::uint64_t* dst) {
      if (!parse_u64(f[i], dst))
        refuse(line, "field '" + names[i] + "': '" + f[i] + "' is not a count");
    };
    count(0, &r.step);
    const std::uint64_t last = rows.empty() ? 0 : rows.back().step;
    if (r.step <= last)
      refuse(line, "field 'step': " + f[0] + " does not follow step " + std::to_string(last));
    parse_finite(f[1], &r.eval_success);
    if (!(r.eval_success >= 0 && r.eval_success <= 1))
      refuse(line, "field 'eval_success': " + f[1] + " is not in [0, 1]");
    parse_finite(f[2], &r.eval_return);
    count(3, &r.eval_episodes);
    count(4, &r.train_episodes);
    count(5, &r.train_successes);
    if (!rows.empty() && r.train_episodes < rows.back().train_episodes)
      refuse(line, "field 'train_episodes': " + f[4] + " is below the previous row's");
    if (!rows.empty() && r.train_successes < rows.back().train_successes)
      refuse(line, "field 'train_successes': " + f[5] + " is below the previous row's");
    if (r.train_successes > r.train_episodes)
      refuse(line, "field 'train_successes': " + f[5] + " is above train_episodes " + f[4]);
    rows.push_back(r);
    if (lines_out != nullptr) lines_out->push_back(lines[k]);
  }
  return rows;
}

std::vector<MetricsRow> read_metrics(const std::string& path) {
  return parse_metrics(path, read_text_file(path, kMaxMetricsBytes));
}

void copy_metrics(const std::string& from, const std::string& to, std::uint64_t step) {
  std::vector<std::string> lines;
  const std::vector<MetricsRow> rows =
      parse_metrics(from, read_text_file(from, kMaxMetricsBytes), /*exact_header=*/true, &lines);
  std::string out = metrics_header();
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (rows[k].step <= step) out += lines[k] + "\n";
  write_file_atomic(to, out);
}

void truncate_metrics(const std::string& path, std::uint64_t step) {
  copy_metrics(path, path, step);
}

}  // namespace agent
