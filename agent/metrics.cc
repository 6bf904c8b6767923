// Writing and reading metrics.csv (see metrics.h).
#include "agent/metrics.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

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

void truncate_metrics(const std::string& path, std::uint64_t step) {
  std::ifstream in(path);
  if (!in) throw FormatError("cannot read " + path);
  std::string line, out;
  bool first = true;
  while (std::getline(in, line)) {
    if (first) {
      out += line + "\n";
      first = false;
      continue;
    }
    if (line.empty()) continue;
    const unsigned long long s = std::strtoull(line.c_str(), nullptr, 10);
    if (s <= step) out += line + "\n";
  }
  write_file_atomic(path, out);
}

std::vector<MetricsRow> read_metrics(const std::string& path) {
  std::ifstream m(path);
  if (!m) throw std::runtime_error(path + " is missing");
  std::string line;
  std::getline(m, line);
  if (line.rfind("step,eval_success,eval_return", 0) != 0)
    throw std::runtime_error(path + " has an unknown header");
  std::vector<MetricsRow> rows;
  double last_step = 0, episodes_before = 0, successes_before = 0;
  while (std::getline(m, line)) {
    if (line.empty()) continue;
    double s = 0, succ = 0, ret = 0, eval_episodes = 0, episodes = 0, successes = 0;
    // sscanf reads "nan" and "inf", and every comparison with NaN is false: finiteness
    // and the ranges are checked explicitly, or a hand-edited row would plot as 0.
    const bool parsed = std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &s, &succ, &ret,
                                    &eval_episodes, &episodes, &successes) == 6;
    const bool finite = std::isfinite(s) && std::isfinite(succ) && std::isfinite(ret) &&
                        std::isfinite(eval_episodes) && std::isfinite(episodes) &&
                        std::isfinite(successes);
    if (!parsed || !finite || !(succ >= 0 && succ <= 1) || !(s > last_step) ||
        !(eval_episodes >= 0) || !(episodes >= episodes_before) ||
        !(successes >= successes_before) || !(successes <= episodes))
      throw std::runtime_error("malformed row in " + path + ": " + line);
    MetricsRow r;
    r.step = static_cast<std::uint64_t>(s);
    r.eval_success = succ;
    r.eval_return = ret;
    r.eval_episodes = static_cast<std::uint64_t>(eval_episodes);
    r.train_episodes = static_cast<std::uint64_t>(episodes);
    r.train_successes = static_cast<std::uint64_t>(successes);
    rows.push_back(r);
    last_step = s;
    episodes_before = episodes;
    successes_before = successes;
  }
  return rows;
}

}  // namespace agent
