// The state of a sweep's cells, read from their run directories and logs/ files, and the
// files through which `loadkit sweep run` and `loadkit sweep cell` record each attempt.
//
//   std::vector<agent::SweepCell> cells = ...;   // agent/sweep_manifest.h, configs filled
//   agent::CellStatus s = agent::cell_status(dir, cells[3]);   // pending/running/done/failed
//   std::string table = agent::status_table(cells, statuses);
//   std::string json = agent::status_json(cells, statuses);    // nlohmann-json
//
// Per cell (run directory NAME): logs/NAME.log (the train command's output, every attempt
// appended), logs/NAME.exit (the last attempt's exit status, one line), logs/NAME.lock
// (flock-held while an attempt runs, so a cell never runs twice at once, and status sees
// it run on any host that shares the directory), logs/NAME.slim (written when `--slim`
// replaced the done run's checkpoint by its slim copy, removed when an attempt starts).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "agent/sweep_manifest.h"

namespace agent {

enum class CellState { kPending, kRunning, kDone, kFailed };
const char* cell_state_name(CellState s);  // "pending", "running", "done", "failed"

struct CellStatus {
  CellState state = CellState::kPending;
  bool resumable = false;        // checkpoint.bin present (a pending cell continues from it)
  std::uint64_t step = 0;        // step of the last metrics.csv row (0: none yet)
  bool has_eval = false;         // metrics.csv has a row
  double last_eval_success = 0;  // that row's eval_success
  int exit_status = -1;          // the last recorded attempt's status (-1: none recorded)
  std::string last_log_line;     // the log's last non-empty line ("" without a log)
  bool slim = false;             // done, and its checkpoint was slimmed (logs/NAME.slim)
};

std::string cell_log_path(const std::string& sweep_dir, const SweepCell& c);
std::string cell_exit_path(const std::string& sweep_dir, const SweepCell& c);
std::string cell_lock_path(const std::string& sweep_dir, const SweepCell& c);
std::string cell_slim_path(const std::string& sweep_dir, const SweepCell& c);

// Throws SweepError when the cell's run directory holds another run: a config.txt that is
// not c.expected_config (the message names the first differing line).
void check_cell_dir(const std::string& sweep_dir, const SweepCell& c);
// check_cell_dir, then: running when its lock is held, done when summary.txt exists, failed
// when the last attempt ended with a status other than 0 or a stop (130, 143), else pending.
CellStatus cell_status(const std::string& sweep_dir, const SweepCell& c);
// A done cell whose checkpoint is still the full one: what --slim slims.
inline bool needs_slim(const CellStatus& s) {
  return s.state == CellState::kDone && s.resumable && !s.slim;
}

// Takes the cell's lock without waiting: the open descriptor, or -1 when another process
// holds it. A file system without flock support gives a descriptor without the lock.
int try_lock_cell(const std::string& sweep_dir, const SweepCell& c);
// True while another process holds the cell's lock (an attempt is running).
bool cell_locked(const std::string& sweep_dir, const SweepCell& c);
// Records an attempt's status (exit code, or 128 + signal) in logs/NAME.exit (atomic).
void record_exit(const std::string& sweep_dir, const SweepCell& c, int status);
// Exit status of a finished attempt that stopped with a checkpoint on SIGINT or SIGTERM.
bool is_stop_status(int status);

// The last non-empty line of a text file (its final 4 KB are read), "" when unreadable.
std::string last_line(const std::string& path);

std::string status_table(const std::vector<SweepCell>& cells, const std::vector<CellStatus>& st);
std::string status_json(const std::vector<SweepCell>& cells, const std::vector<CellStatus>& st);

}  // namespace agent
