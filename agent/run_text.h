// The text files of a run directory, read strictly: the checks every text file gets
// (checked_lines; metrics.csv is parsed on top of them in agent/metrics.h) and config.txt
// ("key value" lines). `train --resume`, `slim` and `report` read them through here, so a
// damaged file is refused the same way everywhere.
//
//   std::vector<agent::ConfigEntry> cfg = agent::read_config_text("runs/x/config.txt");
//   for (const agent::ConfigEntry& e : cfg) e.key, e.value, e.line;
//
// Refusals throw agent::FormatError with one line naming the file, the line and the field
// ("runs/x/config.txt:3: field 'lr': 'nan' is not a finite number"). What is refused in
// every text file: a file that is not a regular file (a symlink to /dev/zero, a FIFO) or
// is over its cap, NUL bytes, invalid UTF-8, a line over kMaxTextLineBytes, a last line
// without its newline (a truncated write). In config.txt: a line that is not "key value",
// a duplicate key, no task or agent line, an unknown task, agent or preset, an integer
// setting that is not a decimal number or overflows 64 bits, a non-finite float setting, a
// learning rate <= 0. Unknown keys are kept (a newer build may add settings).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace agent {

// config.txt is ~400 bytes; the cap leaves room for any number of future settings.
inline constexpr std::uint64_t kMaxConfigTextBytes = 64u << 10;
// The longest line a run's text file can hold (a metrics row is ~110 bytes); longer lines
// are refused, not read.
inline constexpr std::size_t kMaxTextLineBytes = 4096;

struct ConfigEntry {
  std::string key, value;
  int line = 0;  // 1-based
};

// Splits checked text into lines (NUL, UTF-8, line length and the final newline checked;
// an empty text has no lines).
std::vector<std::string> checked_lines(const std::string& path, const std::string& text);

std::vector<ConfigEntry> parse_config_text(const std::string& path, const std::string& text);
std::vector<ConfigEntry> read_config_text(const std::string& path);
// The value of `key` (nullptr when absent).
const ConfigEntry* find_config(const std::vector<ConfigEntry>& cfg, const std::string& key);

// Reads a whole text file of at most `cap` bytes (FormatError naming it otherwise).
std::string read_text_file(const std::string& path, std::uint64_t cap);

// Strict decimal parsing (no sign, no spaces, no overflow; finite for doubles).
bool parse_u64(const std::string& s, std::uint64_t* out);
bool parse_finite(const std::string& s, double* out);

}  // namespace agent
