// agent/sweep_status.h: a cell's state from its run directory and logs/ files.
#include "agent/sweep_status.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "agent/serialize.h"

namespace agent {

namespace {

bool exists(const std::string& path) {
  struct stat sb;
  return stat(path.c_str(), &sb) == 0;
}

std::string read_all(const std::string& path, bool* ok) {
  std::ifstream in(path, std::ios::binary);
  *ok = static_cast<bool>(in);
  std::ostringstream s;
  if (in) s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l)) out.push_back(l);
  return out;
}

// The last metrics.csv row's step and eval_success; false when there is no row.
bool last_metrics_row(const std::string& path, std::uint64_t* step, double* success) {
  bool ok = false;
  const std::vector<std::string> rows = lines_of(read_all(path, &ok));
  if (!ok || rows.size() < 2) return false;
  const std::string& r = rows.back();
  char* end = nullptr;
  const unsigned long long s = std::strtoull(r.c_str(), &end, 10);
  if (end == r.c_str() || *end != ',') return false;
  const double e = std::strtod(end + 1, nullptr);
  *step = s;
  *success = e;
  return true;
}

}  // namespace

const char* cell_state_name(CellState s) {
  switch (s) {
    case CellState::kPending:
      return "pending";
    case CellState::kRunning:
      return "running";
    case CellState::kDone:
      return "done";
    case CellState::kFailed:
      return "failed";
  }
  return "?";
}

std::string cell_log_path(const std::string& dir, const SweepCell& c) {
  return dir + "/logs/" + c.run_dir + ".log";
}
std::string cell_exit_path(const std::string& dir, const SweepCell& c) {
  return dir + "/logs/" + c.run_dir + ".exit";
}
std::string cell_lock_path(const std::string& dir, const SweepCell& c) {
  return dir + "/logs/" + c.run_dir + ".lock";
}
std::string cell_slim_path(const std::string& dir, const SweepCell& c) {
  return dir + "/logs/" + c.run_dir + ".slim";
}

void check_cell_dir(const std::string& dir, const SweepCell& c) {
  const std::string run = dir + "/" + c.run_dir;
  bool ok = false;
  const std::string have = read_all(run + "/config.txt", &ok);
  if (!ok) {
    if (exists(run + "/checkpoint.bin") || exists(run + "/metrics.csv"))
      throw SweepError(run + " holds a run without config.txt: not this sweep's cell " +
                       std::to_string(c.index) + " (move it away)");
    return;  // nothing there yet
  }
  if (have == c.expected_config) return;
  const std::vector<std::string> a = lines_of(have), b = lines_of(c.expected_config);
  std::size_t i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) ++i;
  const std::string got = i < a.size() ? "'" + a[i] + "'" : "nothing";
  const std::string want = i < b.size() ? "'" + b[i] + "'" : "nothing";
  throw SweepError(run + " holds another run, not this sweep's cell " + std::to_string(c.index) +
                   " (its config.txt line " + std::to_string(i + 1) + " is " + got +
                   ", the manifest's command gives " + want + "): move it away or plan elsewhere");
}

int try_lock_cell(const std::string& dir, const SweepCell& c) {
  const std::string path = cell_lock_path(dir, c);
  const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw SweepError("cannot open " + path + " (is the sweep directory writable?)");
  if (flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK) {
    close(fd);
    return -1;
  }
  return fd;  // locked, or a file system without flock: run unguarded
}

bool cell_locked(const std::string& dir, const SweepCell& c) {
  const int fd = open(cell_lock_path(dir, c).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  close(fd);
  return held;
}

void record_exit(const std::string& dir, const SweepCell& c, int status) {
  const std::string path = cell_exit_path(dir, c);
  try {
    write_file_atomic(path, "status " + std::to_string(status) + "\n");
  } catch (const std::exception& e) {
    std::remove((path + ".tmp").c_str());
    throw SweepError(e.what());
  }
}

bool is_stop_status(int status) {
  return status == 128 + 2 || status == 128 + 15;  // SIGINT, SIGTERM: checkpoint written
}

std::string last_line(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return "";
  constexpr long kTail = 4096;  // a log line is far shorter; the tail is enough
  std::fseek(f, 0, SEEK_END);
  const long size = std::ftell(f);
  const long from = size > kTail ? size - kTail : 0;
  std::fseek(f, from, SEEK_SET);
  std::string tail(static_cast<std::size_t>(size - from), '\0');
  const std::size_t got = std::fread(&tail[0], 1, tail.size(), f);
  std::fclose(f);
  tail.resize(got);
  std::string last;
  for (const std::string& l : lines_of(tail)) {
    std::string t = l;
    while (!t.empty() && (t.back() == '\r' || t.back() == ' ')) t.pop_back();
    // a progress bar's carriage returns: keep what was drawn last
    const std::size_t cr = t.rfind('\r');
    if (cr != std::string::npos) t = t.substr(cr + 1);
    if (!t.empty()) last = t;
  }
  return last;
}

CellStatus cell_status(const std::string& dir, const SweepCell& c) {
  check_cell_dir(dir, c);
  CellStatus s;
  const std::string run = dir + "/" + c.run_dir;
  s.resumable = exists(run + "/checkpoint.bin");
  s.has_eval = last_metrics_row(run + "/metrics.csv", &s.step, &s.last_eval_success);
  s.last_log_line = last_line(cell_log_path(dir, c));
  bool ok = false;
  const std::string ex = read_all(cell_exit_path(dir, c), &ok);
  int status = 0;
  if (ok && std::sscanf(ex.c_str(), "status %d", &status) == 1) s.exit_status = status;
  if (cell_locked(dir, c))
    s.state = CellState::kRunning;
  else if (exists(run + "/summary.txt"))
    s.state = CellState::kDone;
  else if (s.exit_status > 0 && !is_stop_status(s.exit_status))
    s.state = CellState::kFailed;
  else
    s.state = CellState::kPending;
  s.slim = s.state == CellState::kDone && exists(cell_slim_path(dir, c));
  return s;
}

std::string status_table(const std::vector<SweepCell>& cells, const std::vector<CellStatus>& st) {
  std::ostringstream o;
  int counts[4] = {0, 0, 0, 0};
  char line[512];
  std::snprintf(line, sizeof line, "%5s  %-36s %-8s %9s %9s  %s\n", "cell", "run", "state", "step",
                "eval", "note");
  o << line;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const CellStatus& s = st[i];
    ++counts[static_cast<int>(s.state)];
    char eval[32] = "-";
    if (s.has_eval) std::snprintf(eval, sizeof eval, "%.3f", s.last_eval_success);
    std::string note;
    if (s.state == CellState::kFailed)
      note = "exit " + std::to_string(s.exit_status) + ": " + s.last_log_line;
    else if (s.state == CellState::kPending && s.resumable)
      note = "resumes from its checkpoint";
    else if (s.slim)
      note = "slim checkpoint";
    std::snprintf(line, sizeof line, "%5d  %-36s %-8s %9llu %9s  %s\n", cells[i].index,
                  cells[i].run_dir.c_str(), cell_state_name(s.state),
                  static_cast<unsigned long long>(s.step), eval, note.c_str());
    o << line;
  }
  o << cells.size() << " cells: " << counts[2] << " done, " << counts[1] << " running, "
    << counts[3] << " failed, " << counts[0] << " pending\n";
  return o.str();
}

std::string status_json(const std::vector<SweepCell>& cells, const std::vector<CellStatus>& st) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const CellStatus& s = st[i];
    nlohmann::ordered_json c = {{"cell", cells[i].index},
                                {"task", cells[i].task},
                                {"agent", cells[i].agent},
                                {"seed", cells[i].seed},
                                {"run_dir", cells[i].run_dir},
                                {"state", cell_state_name(s.state)},
                                {"step", s.step},
                                {"steps", cells[i].steps},
                                {"resumable", s.resumable},
                                {"slim", s.slim}};
    c["last_eval_success"] =
        s.has_eval ? nlohmann::ordered_json(s.last_eval_success) : nlohmann::ordered_json();
    c["exit_status"] =
        s.exit_status >= 0 ? nlohmann::ordered_json(s.exit_status) : nlohmann::ordered_json();
    c["last_log_line"] = s.last_log_line;
    j.push_back(c);
  }
  return nlohmann::ordered_json{{"cells", j}}.dump(2) + "\n";
}

}  // namespace agent
