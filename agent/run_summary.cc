#include "agent/run_summary.h"

#include <cstdio>
#include <sstream>
#include <vector>

#include "agent/run_text.h"
#include "agent/serialize.h"
#include "engine/fingerprint.h"

namespace agent {

namespace {

// A summary line is ~200 bytes; a file far larger is not one.
constexpr std::uint64_t kMaxSummaryBytes = 4096;

bool parse_hex64(const std::string& s, std::uint64_t* out) {
  if (s.size() != 16) return false;
  std::uint64_t v = 0;
  for (const char ch : s) {
    int d;
    if (ch >= '0' && ch <= '9')
      d = ch - '0';
    else if (ch >= 'a' && ch <= 'f')
      d = ch - 'a' + 10;
    else
      return false;
    v = v << 4 | static_cast<std::uint64_t>(d);
  }
  *out = v;
  return true;
}

}  // namespace

std::string summary_text(const RunSummary& s) {
  const char* const kFormat =
      "done: task %s agent %s preset %s seed %llu steps %llu episodes %llu max eval success "
      "%.3f final %.3f updates %llu train time %.0f s weights %s\n";
  const auto print = [&](char* out, std::size_t cap) {
    return std::snprintf(out, cap, kFormat, s.task.c_str(), s.agent.c_str(), s.preset.c_str(),
                         static_cast<unsigned long long>(s.seed),
                         static_cast<unsigned long long>(s.steps),
                         static_cast<unsigned long long>(s.episodes), s.max_eval_success,
                         s.final_eval_success, static_cast<unsigned long long>(s.updates),
                         s.train_seconds, engine::hex64(s.weights).c_str());
  };
  std::string line(static_cast<std::size_t>(print(nullptr, 0)) + 1, '\0');
  line.resize(static_cast<std::size_t>(print(&line[0], line.size())));
  return line;
}

RunSummary parse_summary(const std::string& path, const std::string& text) {
  const auto bad = [&](const std::string& what) {
    return FormatError(path + ": not a run summary (" + what + ")");
  };
  if (text.empty() || text.back() != '\n' || text.find('\n') != text.size() - 1)
    throw bad("one line ending in a newline expected");
  std::vector<std::string> t;
  std::istringstream in(text);
  for (std::string w; in >> w;) t.push_back(w);
  // the words in order, each followed by a value or not
  struct Word {
    const char* text;
    bool value;
  };
  static const Word kWords[] = {
      {"done:", false}, {"task", true},    {"agent", true},    {"preset", true},
      {"seed", true},   {"steps", true},   {"episodes", true}, {"max", false},
      {"eval", false},  {"success", true}, {"final", true},    {"updates", true},
      {"train", false}, {"time", true},    {"s", false},       {"weights", true}};
  std::vector<std::string> values;
  std::size_t i = 0;
  for (const Word& w : kWords) {
    if (i >= t.size() || t[i] != w.text) throw bad(std::string("\"") + w.text + "\" expected");
    ++i;
    if (!w.value) continue;
    if (i >= t.size()) throw bad(std::string("a value after \"") + w.text + "\" expected");
    values.push_back(t[i++]);
  }
  if (i != t.size()) throw bad("text after the weights");
  RunSummary s;
  s.task = values[0];
  s.agent = values[1];
  s.preset = values[2];
  const auto u64 = [&](const std::string& v, const char* name, std::uint64_t* out) {
    if (!parse_u64(v, out)) throw bad(std::string(name) + " " + v);
  };
  const auto real = [&](const std::string& v, const char* name, double* out) {
    if (!parse_finite(v, out) || *out < 0) throw bad(std::string(name) + " " + v);
  };
  u64(values[3], "seed", &s.seed);
  u64(values[4], "steps", &s.steps);
  u64(values[5], "episodes", &s.episodes);
  real(values[6], "max eval success", &s.max_eval_success);
  real(values[7], "final", &s.final_eval_success);
  u64(values[8], "updates", &s.updates);
  real(values[9], "train time", &s.train_seconds);
  if (s.max_eval_success > 1 || s.final_eval_success > s.max_eval_success)
    throw bad("success rates " + values[6] + " and " + values[7]);
  if (!parse_hex64(values[10], &s.weights)) throw bad("weights " + values[10]);
  return s;
}

RunSummary read_summary(const std::string& path) {
  return parse_summary(path, read_text_file(path, kMaxSummaryBytes));
}

}  // namespace agent
