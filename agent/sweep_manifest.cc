// agent/sweep_manifest.h: planning a sweep's cells and the manifest.tsv that lists them.
#include "agent/sweep_manifest.h"

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>

#include "agent/agents.h"
#include "engine/binary_io.h"
#include "kitchen/model.h"

namespace agent {

namespace {

constexpr const char* kMagic = "# loadkit sweep manifest v1";
constexpr const char* kColumns = "index\ttask\tagent\tseed\trun_dir\tcommand";
// seeds are decimal with at most this many digits: below 2^63, so no overflow on reading
constexpr std::size_t kMaxSeedDigits = 18;
// A manifest's size: kMaxSweepCells lines of at most 4 KiB each (a planned line is ~150
// bytes); a larger file is refused before it is read.
constexpr std::uint64_t kMaxManifestBytes = kMaxSweepCells * 4096;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (const char ch : s) {
    if (ch == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

bool parse_decimal(const std::string& s, std::uint64_t* out) {
  if (s.empty() || s.size() > kMaxSeedDigits) return false;
  std::uint64_t v = 0;
  for (const char ch : s) {
    if (ch < '0' || ch > '9') return false;
    v = v * 10 + static_cast<std::uint64_t>(ch - '0');
  }
  *out = v;
  return true;
}

// The manifest's numbers are written by std::to_string: no sign, no leading zero.
bool parse_canonical(const std::string& s, std::uint64_t* out) {
  return !(s.size() > 1 && s[0] == '0') && parse_decimal(s, out);
}

// Input text as a message shows it: on one line (control and non-ASCII bytes as \xNN),
// at most kShownBytes of it.
constexpr std::size_t kShownBytes = 64;  // enough to recognise a list or a field
std::string shown(const std::string& s) {
  static const char* const kHex = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < kShownBytes; ++i) {
    const unsigned char ch = static_cast<unsigned char>(s[i]);
    if (ch < 0x20 || ch >= 0x7f || ch == '\\') {
      out += "\\x";
      out += kHex[ch >> 4];
      out += kHex[ch & 15];
    } else {
      out += static_cast<char>(ch);
    }
  }
  if (s.size() > kShownBytes) out += "...";
  return out;
}

std::string run_dir_name(const std::string& task, const std::string& agent, std::uint64_t seed) {
  return task + "-" + agent + "-" + std::to_string(seed);
}

// The value after `flag` in args, or "" (and *count the number of times it occurs).
std::string flag_value(const std::vector<std::string>& args, const std::string& flag, int* count) {
  std::string v;
  *count = 0;
  for (std::size_t i = 0; i < args.size(); ++i)
    if (args[i] == flag) {
      ++*count;
      v = i + 1 < args.size() ? args[i + 1] : "";
    }
  return v;
}

}  // namespace

std::vector<std::uint64_t> parse_seed_list(const std::string& text) {
  std::vector<std::uint64_t> out;
  for (const std::string& item : split(text, ',')) {
    const std::size_t dash = item.find('-');
    std::uint64_t lo = 0, hi = 0;
    const bool ok = dash == std::string::npos
                        ? parse_decimal(item, &lo) && (hi = lo, true)
                        : parse_decimal(item.substr(0, dash), &lo) &&
                              parse_decimal(item.substr(dash + 1), &hi) && lo <= hi;
    if (!ok)
      throw SweepError("bad seed list '" + shown(text) +
                       "' (expected e.g. 1-5 or 1,3,7: ascending numbers)");
    if (hi - lo >= kMaxSweepCells)
      throw SweepError("seed range '" + shown(item) + "' has more than " +
                       std::to_string(kMaxSweepCells) + " seeds");
    for (std::uint64_t s = lo; s <= hi; ++s) {
      if (out.size() == kMaxSweepCells)
        throw SweepError("the seed list has more than " + std::to_string(kMaxSweepCells) +
                         " seeds");
      if (!out.empty() && s <= out.back())
        throw SweepError("bad seed list '" + shown(text) + "': seeds must ascend without repeats");
      out.push_back(s);
    }
  }
  return out;
}

std::vector<std::string> parse_name_list(const std::string& text, const std::string& what) {
  std::vector<std::string> out = split(text, ',');
  std::set<std::string> seen;
  for (const std::string& n : out) {
    if (n.empty()) throw SweepError("empty name in the " + what + " list '" + shown(text) + "'");
    if (!seen.insert(n).second) throw SweepError(what + " '" + shown(n) + "' is listed twice");
  }
  return out;
}

bool is_safe_token(const std::string& t) {
  if (t.empty()) return false;
  for (const char ch : t) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                    (ch >= '0' && ch <= '9') || ch == '.' || ch == '_' || ch == '+' || ch == '-' ||
                    ch == '=' || ch == ',' || ch == ':' || ch == '/';
    if (!ok) return false;
  }
  return true;
}

std::vector<SweepCell> plan_cells(const SweepSpec& spec) {
  for (const std::string& a : spec.train_args)
    if (!is_safe_token(a))
      throw SweepError("train argument '" + a +
                       "' has a character a manifest cannot hold (allowed: letters, digits, "
                       "._+-=,:/)");
  const std::size_t n = spec.tasks.size() * spec.agents.size() * spec.seeds.size();
  if (n == 0) throw SweepError("a sweep needs at least one task, agent and seed");
  if (n > kMaxSweepCells)
    throw SweepError("the sweep has " + std::to_string(n) + " cells, more than " +
                     std::to_string(kMaxSweepCells));
  std::vector<SweepCell> cells;
  for (const std::string& t : spec.tasks)
    for (const std::string& a : spec.agents)
      for (const std::uint64_t s : spec.seeds) {
        SweepCell c;
        c.index = static_cast<int>(cells.size());
        c.task = t;
        c.agent = a;
        c.seed = s;
        c.run_dir = run_dir_name(t, a, s);
        c.train_args = {"--task", t, "--agent", a, "--seed", std::to_string(s)};
        c.train_args.insert(c.train_args.end(), spec.train_args.begin(), spec.train_args.end());
        c.train_args.push_back("--out");
        c.train_args.push_back(c.run_dir);
        cells.push_back(c);
      }
  return cells;
}

std::string cell_command(const SweepCell& c) {
  std::string s = "loadkit train";
  for (const std::string& a : c.train_args) s += " " + a;
  return s;
}

std::string manifest_text(const std::vector<SweepCell>& cells) {
  std::ostringstream o;
  o << kMagic << "\n" << kColumns << "\n";
  for (const SweepCell& c : cells)
    o << c.index << "\t" << c.task << "\t" << c.agent << "\t" << c.seed << "\t" << c.run_dir << "\t"
      << cell_command(c) << "\n";
  return o.str();
}

std::vector<SweepCell> parse_manifest(const std::string& text, const std::string& path) {
  std::vector<std::string> lines = split(text, '\n');
  if (lines.empty() || lines.back() != "")
    throw SweepError(path + ": truncated (no newline at the end)");
  lines.pop_back();
  if (lines.size() < 2 || lines[0] != kMagic || lines[1] != kColumns)
    throw SweepError(path + ": not a loadkit sweep manifest (its first lines must be '" +
                     std::string(kMagic) + "' and the column names)");
  std::vector<SweepCell> cells;
  std::set<std::string> dirs;
  for (std::size_t i = 2; i < lines.size(); ++i) {
    const std::string at = path + " line " + std::to_string(i + 1) + ": ";
    const std::vector<std::string> f = split(lines[i], '\t');
    if (f.size() != 6)
      throw SweepError(at + "expected 6 tab-separated fields, found " + std::to_string(f.size()));
    SweepCell c;
    std::uint64_t index = 0;
    if (!parse_canonical(f[0], &index) || index != cells.size())
      throw SweepError(at + "index '" + shown(f[0]) + "' should be " +
                       std::to_string(cells.size()));
    c.index = static_cast<int>(index);
    kitchen::TaskId task;
    if (!kitchen::parse_task(f[1], &task))
      throw SweepError(at + "unknown task '" + shown(f[1]) + "'");
    c.task = f[1];
    AgentSpec spec;
    if (!parse_agent(f[2], &spec)) throw SweepError(at + "unknown agent '" + shown(f[2]) + "'");
    c.agent = f[2];
    if (!parse_canonical(f[3], &c.seed))
      throw SweepError(at + "seed '" + shown(f[3]) + "' is not a number without leading zeros");
    if (f[4] != run_dir_name(c.task, c.agent, c.seed))
      throw SweepError(at + "run directory '" + shown(f[4]) + "' should be " +
                       run_dir_name(c.task, c.agent, c.seed));
    c.run_dir = f[4];
    if (!dirs.insert(c.run_dir).second)
      throw SweepError(at + "run directory '" + c.run_dir + "' is listed twice");
    const std::vector<std::string> words = split(f[5], ' ');
    if (words.size() < 2 || words[0] != "loadkit" || words[1] != "train")
      throw SweepError(at + "the command must start with 'loadkit train'");
    c.train_args.assign(words.begin() + 2, words.end());
    for (const std::string& w : c.train_args)
      if (!is_safe_token(w))
        throw SweepError(at + "command word '" + shown(w) +
                         "' is empty or has an unsafe character");
    const std::pair<const char*, std::string> must[] = {
        {"--task", c.task}, {"--agent", c.agent}, {"--seed", f[3]}, {"--out", c.run_dir}};
    for (const auto& [flag, want] : must) {
      int count = 0;
      const std::string v = flag_value(c.train_args, flag, &count);
      if (count != 1 || v != want)
        throw SweepError(at + "the command must give " + flag + " " + want + " once");
    }
    for (const char* banned : {"--resume", "--quiet"})
      if (std::find(c.train_args.begin(), c.train_args.end(), banned) != c.train_args.end())
        throw SweepError(at + "the command must not give " + banned + " (the sweep adds it)");
    cells.push_back(c);
    if (cells.size() > kMaxSweepCells)
      throw SweepError(path + ": more than " + std::to_string(kMaxSweepCells) + " cells");
  }
  if (cells.empty()) throw SweepError(path + ": no cells");
  return cells;
}

std::vector<SweepCell> read_manifest(const std::string& sweep_dir) {
  const std::string path = sweep_dir + "/manifest.tsv";
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw SweepError("cannot read " + path + " (not a sweep directory? see loadkit sweep plan)");
  std::string text, err;  // a bounded read: a link to /dev/zero or a FIFO is refused at once
  if (!engine::read_text_capped(path, kMaxManifestBytes, &text, &err)) throw SweepError(err);
  return parse_manifest(text, path);
}

std::string sbatch_text(const std::string& name, const std::string& loadkit_path) {
  std::ostringstream o;
  o << "#!/bin/bash\n"
    << "# loadkit sweep '" << name << "': array task K runs cell K of manifest.tsv.\n"
    << "# Submit with `loadkit sweep slurm DIR` (it adds --array, --chdir and the partition,\n"
    << "# time and CPU options). 120 s before the time limit the batch shell gets SIGUSR1:\n"
    << "# the cell writes its checkpoint and requeues itself, and resumes where it stopped.\n"
    << "# Arguments after the script (sbatch sweep.sbatch --slim) go to loadkit sweep cell.\n"
    << "#SBATCH --job-name=" << name << "\n"
    << "#SBATCH --output=logs/slurm-%A_%a.out\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --requeue\n"
    << "#SBATCH --signal=B:USR1@120\n"
    << "#SBATCH --ntasks=1\n"
    << "exec \"${LOADKIT:-" << loadkit_path << "}\" sweep cell . \"$SLURM_ARRAY_TASK_ID\" \"$@\"\n";
  return o.str();
}

}  // namespace agent
