#include "agent/run_text.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <set>

#include "agent/agents.h"
#include "agent/serialize.h"
#include "engine/binary_io.h"
#include "kitchen/model.h"

namespace agent {

namespace {

[[noreturn]] void refuse(const std::string& path, int line, const std::string& why) {
  throw FormatError(path + (line > 0 ? ":" + std::to_string(line) : "") + ": " + why);
}

// Length of the valid UTF-8 sequence at s[i] (0 when invalid): no overlongs, no surrogates,
// nothing above U+10FFFF.
std::size_t utf8_length(const std::string& s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned lo = 0x80, hi = 0xBF;
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;
    if (c == 0xED) hi = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  if (b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (b(i + k) < 0x80 || b(i + k) > 0xBF) return 0;
  return n;
}

// Settings of config.txt whose values are checked (others are kept as written).
const char* const kIntegerKeys[] = {"seed",          "steps",       "eval_every",
                                    "eval_frames",   "learn_start", "update_every",
                                    "replay_frames", "sil_frames",  "patch"};
const char* const kFloatKeys[] = {"eval_epsilon", "lr", "target_tau", "q_init",
                                  "model_temperature"};

bool in(const char* const* list, std::size_t n, const std::string& key) {
  for (std::size_t k = 0; k < n; ++k)
    if (key == list[k]) return true;
  return false;
}

void check_value(const std::string& path, const ConfigEntry& e) {
  const auto field = [&](const std::string& why) {
    refuse(path, e.line, "field '" + e.key + "': " + why);
  };
  if (e.key == "task") {
    kitchen::TaskId t;
    if (!kitchen::parse_task(e.value, &t)) field("unknown task '" + e.value + "'");
  } else if (e.key == "agent") {
    AgentSpec s;
    if (!parse_agent(e.value, &s)) field("unknown agent '" + e.value + "'");
  } else if (e.key == "preset") {
    if (e.value != "paper" && e.value != "compact" && e.value != "tiny")
      field("unknown preset '" + e.value + "'");
  } else if (in(kIntegerKeys, sizeof kIntegerKeys / sizeof *kIntegerKeys, e.key)) {
    std::uint64_t v;
    if (!parse_u64(e.value, &v)) field("'" + e.value + "' is not a 64-bit decimal integer");
  } else if (in(kFloatKeys, sizeof kFloatKeys / sizeof *kFloatKeys, e.key)) {
    double v;
    if (!parse_finite(e.value, &v)) field("'" + e.value + "' is not a finite number");
    if (e.key == "lr" && !(v > 0)) field("'" + e.value + "' is not positive");
  } else if (e.key == "visibility") {
    kitchen::Visibility v;
    if (!kitchen::parse_rendered_visibility(e.value, &v))
      field("unknown visibility '" + e.value + "'");
  } else if (e.key == "layout") {
    std::uint64_t v;
    if (!parse_u64(e.value, &v) || v > 1000)
      field("unknown layout '" + e.value + "'");
    else if (!kitchen::valid_layout(static_cast<long long>(v)))
      field(kitchen::layout_error(static_cast<long long>(v)));
  } else if (e.key == "sil_return_bound" || e.key == "epsilon_from_first_success" ||
             e.key == "td_target_bound") {
    if (e.value != "0" && e.value != "1") field("'" + e.value + "' is not 0 or 1");
  }
}

}  // namespace

bool parse_u64(const std::string& s, std::uint64_t* out) {
  if (s.empty() || s.size() > 20) return false;
  std::uint64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    const std::uint64_t d = static_cast<std::uint64_t>(c - '0');
    if (v > (~0ull - d) / 10) return false;  // overflow
    v = v * 10 + d;
  }
  *out = v;
  return true;
}

bool parse_finite(const std::string& s, double* out) {
  // digits, sign, point and exponent only: strtod would also take "nan", "inf", hex, spaces
  if (s.empty() || s.size() > 64 || s.find_first_not_of("0123456789+-.eE") != std::string::npos)
    return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

std::vector<std::string> checked_lines(const std::string& path, const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  int line = 1;
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (c == '\0') refuse(path, line, "NUL byte");
    if (c == '\n') {
      lines.push_back(text.substr(start, i - start));
      start = ++i;
      ++line;
      continue;
    }
    const std::size_t n = utf8_length(text, i);
    if (n == 0) refuse(path, line, "not UTF-8 text");
    i += n;
    if (i - start > kMaxTextLineBytes)
      refuse(path, line, "line longer than " + std::to_string(kMaxTextLineBytes) + " bytes");
  }
  if (start != text.size()) refuse(path, line, "last line has no newline (truncated file)");
  return lines;
}

std::vector<ConfigEntry> parse_config_text(const std::string& path, const std::string& text) {
  const std::vector<std::string> lines = checked_lines(path, text);
  std::vector<ConfigEntry> out;
  std::set<std::string> seen;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const int line = static_cast<int>(k + 1);
    const std::string& l = lines[k];
    const std::size_t sp = l.find(' ');
    if (sp == 0 || sp == std::string::npos) refuse(path, line, "not a 'key value' line");
    ConfigEntry e{l.substr(0, sp), l.substr(sp + 1), line};
    if (e.key.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
      refuse(path, line, "bad key '" + e.key + "'");
    if (!seen.insert(e.key).second) refuse(path, line, "duplicate key '" + e.key + "'");
    check_value(path, e);
    out.push_back(std::move(e));
  }
  for (const char* required : {"task", "agent"})
    if (find_config(out, required) == nullptr)
      refuse(path, 0, std::string("no '") + required + "' line");
  return out;
}

std::vector<ConfigEntry> read_config_text(const std::string& path) {
  return parse_config_text(path, read_text_file(path, kMaxConfigTextBytes));
}

const ConfigEntry* find_config(const std::vector<ConfigEntry>& cfg, const std::string& key) {
  for (const ConfigEntry& e : cfg)
    if (e.key == key) return &e;
  return nullptr;
}

std::string read_text_file(const std::string& path, std::uint64_t cap) {
  std::string text, err;
  if (!engine::read_text_capped(path, cap, &text, &err)) throw FormatError(err);
  return text;
}

}  // namespace agent
