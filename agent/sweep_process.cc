// agent/sweep_process.h: cells as child processes, their signals, the progress line.
#include "agent/sweep_process.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <thread>

#include "agent/duration_text.h"
#include "agent/serialize.h"
#include "agent/sweep_status.h"
#include "nets/thread_pool.h"

namespace agent {

namespace {

volatile std::sig_atomic_t g_signal = 0;   // the last stop signal received
volatile std::sig_atomic_t g_signals = 0;  // how many
extern "C" void on_signal(int sig) {
  g_signal = sig;
  g_signals = g_signals + 1;
}

void install(std::initializer_list<int> sigs) {
  g_signal = 0;
  g_signals = 0;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (const int s : sigs) sigaction(s, &sa, nullptr);
}

void restore(std::initializer_list<int> sigs) {
  for (const int s : sigs) std::signal(s, SIG_DFL);
}

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool exists(const std::string& path) {
  struct stat sb;
  return stat(path.c_str(), &sb) == 0;
}

std::string timestamp() {
  char b[32];
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return b;
}

int decode(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return 1;
}

struct Launch {
  pid_t pid = -1;
  int lock_fd = -1;
  std::size_t cell = 0;
  bool slimming = false;  // the child is `loadkit slim`, not the cell's train
};

// Forks args (args[0]: the loadkit binary) in the sweep directory, its output appended to
// the cell's log after the line `head`; the child inherits `lock`, so the cell stays locked
// until it ends whatever the runner does. own_group: the child leads its own process
// group, so a terminal's Ctrl-C reaches the runner only, which then stops the cells one by
// one. Closes `lock` and throws SweepError when the log cannot be written or fork fails.
void spawn_logged(const std::string& dir, const SweepCell& c, std::vector<std::string> args,
                  const std::string& head, int lock, bool own_group, Launch* out) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(&a[0]);
  argv.push_back(nullptr);
  const std::string log = cell_log_path(dir, c);
  const int log_fd = open(log.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (log_fd < 0) {
    close(lock);
    throw SweepError("cannot write " + log);
  }
  if (write(log_fd, head.data(), head.size()) < 0) {
    close(lock);
    close(log_fd);
    throw SweepError("cannot write " + log);
  }
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    close(lock);
    close(log_fd);
    throw SweepError("fork failed for cell " + std::to_string(c.index));
  }
  if (pid == 0) {  // child: async-signal-safe calls only, then exec
    if (own_group) setpgid(0, 0);
    const int null_fd = open("/dev/null", O_RDONLY);
    if (null_fd >= 0) dup2(null_fd, 0);
    dup2(log_fd, 1);
    dup2(log_fd, 2);
    fcntl(lock, F_SETFD, 0);
    for (const int s : {SIGINT, SIGTERM, SIGUSR1}) signal(s, SIG_DFL);
    if (chdir(dir.c_str()) != 0) _exit(126);
    execv(argv[0], argv.data());
    const char msg[] = "loadkit sweep: cannot run the loadkit binary\n";
    if (write(2, msg, sizeof msg - 1) < 0) _exit(127);
    _exit(127);
  }
  close(log_fd);
  out->pid = pid;
  out->lock_fd = lock;
}

// A thread count as a command line or SLURM_CPUS_PER_TASK gives it: 0 for anything but a
// decimal in [1, 1000] (a planned --threads 0 is then refused by train in one line; its own
// bound is nets::kMaxThreads).
int thread_count(const char* text) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text, &end, 10);
  return errno == 0 && end != text && *end == '\0' && v >= 1 && v <= 1000 ? static_cast<int>(v) : 0;
}

// The value of a planned command's --threads (either spelling; at, len: where its tokens
// are), len 0 when it has none.
int planned_threads(const std::vector<std::string>& args, std::size_t* at, std::size_t* len) {
  *len = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--threads" && i + 1 < args.size()) {
      *at = i;
      *len = 2;
      return thread_count(args[i + 1].c_str());
    }
    if (a.rfind("--threads=", 0) == 0) {
      *at = i;
      *len = 1;
      return thread_count(a.c_str() + 10);
    }
  }
  return 0;
}

// Forks `loadkit train` for cell c in dir with `threads` learner threads; false when
// another process holds the cell. A new attempt makes the cell's slim record stale.
bool start_cell(const std::string& dir, const SweepCell& c, const std::string& loadkit, int threads,
                bool own_group, Launch* out) {
  const int lock = try_lock_cell(dir, c);
  if (lock < 0) return false;
  std::remove(cell_slim_path(dir, c).c_str());
  const bool resume = exists(dir + "/" + c.run_dir + "/checkpoint.bin");
  std::vector<std::string> args = {loadkit, "train"};
  if (resume) {
    args.insert(args.end(), {"--resume", c.run_dir});
  } else {
    args.insert(args.end(), c.train_args.begin(), c.train_args.end());
    std::size_t at = 0, len = 0;
    planned_threads(c.train_args, &at, &len);  // replaced by the one --threads below
    if (len > 0) args.erase(args.begin() + 2 + at, args.begin() + 2 + at + len);
  }
  args.insert(args.end(), {"--threads", std::to_string(threads)});
  std::string command = "loadkit";
  for (std::size_t i = 1; i < args.size(); ++i) command += " " + args[i];
  spawn_logged(dir, c, args,
               "== loadkit sweep: cell " + std::to_string(c.index) +
                   (resume ? " resumes" : " starts") + " at " + timestamp() + ": " + command +
                   " ==\n",
               lock, own_group, out);
  out->slimming = false;
  return true;
}

// Forks `loadkit slim RUN_DIR` (in place) for done cell c; false when the cell is locked.
bool start_slim(const std::string& dir, const SweepCell& c, const std::string& loadkit,
                bool own_group, Launch* out) {
  const int lock = try_lock_cell(dir, c);
  if (lock < 0) return false;
  spawn_logged(dir, c, {loadkit, "slim", c.run_dir},
               "== loadkit sweep: cell " + std::to_string(c.index) + " slims its checkpoint at " +
                   timestamp() + " ==\n",
               lock, own_group, out);
  out->slimming = true;
  return true;
}

// Ends a slim child: records success in logs/NAME.slim, releases the lock; returns the
// status.
int finish_slim(const std::string& dir, const SweepCell& c, Launch& l, int wait_status) {
  int status = decode(wait_status);
  if (status == 0) {
    try {
      write_file_atomic(cell_slim_path(dir, c), "slim\n");
    } catch (const std::exception&) {
      status = 1;  // the checkpoint is slim, but unrecorded: the next --slim does it again
    }
  }
  close(l.lock_fd);
  l.lock_fd = -1;
  return status;
}

// Records the attempt's status, releases the lock; returns the status.
int finish_cell(const std::string& dir, const SweepCell& c, Launch& l, int wait_status) {
  const int status = decode(wait_status);
  record_exit(dir, c, status);
  close(l.lock_fd);
  l.lock_fd = -1;
  return status;
}

// Steps done by a cell: its budget when done, else the step of its log's last progress
// line ("step N/M ..."), else its last metrics row.
std::uint64_t steps_reached(const std::string& dir, const SweepCell& c, bool done) {
  if (done) return c.steps;
  unsigned long long s = 0, total = 0;
  const std::string l = last_line(cell_log_path(dir, c));
  if (std::sscanf(l.c_str(), "step %llu/%llu", &s, &total) == 2) return s;
  CellStatus st;
  try {
    st = cell_status(dir, c);
  } catch (const SweepError&) {
    return 0;
  }
  return st.step;
}

}  // namespace

int cell_threads(const SweepCell& c, int threads, int jobs, int allocated) {
  if (threads > 0) return threads;
  std::size_t at = 0, len = 0;
  const int planned = planned_threads(c.train_args, &at, &len);
  if (len > 0) return planned;
  if (allocated > 0) return std::min(allocated, nets::kMaxThreads);
  const int share = nets::usable_cpus() / (jobs > 0 ? jobs : 1);
  return std::min(std::max(share, 1), nets::kMaxThreads);
}

SweepRunResult run_sweep(const std::string& dir, const std::vector<SweepCell>& cells,
                         const SweepRunOptions& o) {
  // every cell directory is checked before anything starts
  std::vector<std::size_t> todo, slim_todo;  // cells to train; done cells to slim
  SweepRunResult r;
  std::vector<bool> done(cells.size(), false);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const CellStatus s = cell_status(dir, cells[i]);
    if (s.state == CellState::kDone) {
      done[i] = true, ++r.done;
      if (o.slim && needs_slim(s)) slim_todo.push_back(i);
    } else {
      todo.push_back(i);
    }
  }
  const bool tty = isatty(fileno(o.out)) != 0;
  std::uint64_t total = 0, start_steps = 0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    total += cells[i].steps;
    start_steps += steps_reached(dir, cells[i], done[i]);
  }
  std::vector<Launch> running;
  std::size_t next = 0;
  int stops_sent = 0;
  const double t0 = now();
  double last_draw = 0, last_logged = 0;
  std::string last_line_drawn;
  install({SIGINT, SIGTERM});
  auto draw = [&](bool force) {
    const double t = now();
    if (!force && t - last_draw < 1.0) return;
    last_draw = t;
    std::uint64_t reached = 0;
    for (std::size_t i = 0; i < cells.size(); ++i) reached += steps_reached(dir, cells[i], done[i]);
    const double rate = (static_cast<double>(reached) - start_steps) / std::max(1e-9, t - t0);
    const std::string eta = rate > 0 && reached < total
                                ? duration_text(static_cast<double>(total - reached) / rate)
                                : (reached >= total ? "0m00s" : "--");
    const int pending = static_cast<int>(todo.size() - next);
    char counts[160];
    std::snprintf(counts, sizeof counts, "sweep: %d/%zu done, %zu running, %d failed, %d waiting",
                  r.done, cells.size(), running.size(), r.failed, pending);
    // a terminal's line is redrawn in place; a log gets a line when a count changes, or
    // once a minute
    if (tty)
      std::fprintf(o.out, "\r%s, eta %s\033[K", counts, eta.c_str());
    else if (counts != last_line_drawn || t - last_logged >= 60.0) {
      std::fprintf(o.out, "%s, eta %s\n", counts, eta.c_str());
      last_logged = t;
    }
    last_line_drawn = counts;
    std::fflush(o.out);
  };
  auto say = [&](const std::string& msg) {
    std::fprintf(o.out, "%s%s\n", tty ? "\r\033[K" : "", msg.c_str());
    last_line_drawn.clear();
  };
  while (true) {
    // start cells while there is room and no stop was asked for; slims first, as they
    // free the disk the next cells fill
    while (g_signals == 0 && running.size() < static_cast<std::size_t>(o.jobs) &&
           (!slim_todo.empty() || next < todo.size())) {
      const bool slim = !slim_todo.empty();
      const std::size_t i = slim ? slim_todo.front() : todo[next++];
      if (slim) slim_todo.erase(slim_todo.begin());
      Launch l;
      l.cell = i;
      if (slim ? start_slim(dir, cells[i], o.loadkit, /*own_group=*/true, &l)
               : start_cell(dir, cells[i], o.loadkit, cell_threads(cells[i], o.threads, o.jobs),
                            /*own_group=*/true, &l))
        running.push_back(l);
      else {
        ++r.busy;
        say("sweep: cell " + std::to_string(cells[i].index) + " (" + cells[i].run_dir +
            ") is running elsewhere (its lock is held): skipped");
      }
    }
    if (running.empty()) break;
    // a stop: SIGTERM to every running cell once; a second signal kills them
    if (g_signals > 0 && stops_sent == 0) {
      for (const Launch& l : running) kill(l.pid, SIGTERM);
      stops_sent = 1;
      say("sweep: stopping: " + std::to_string(running.size()) +
          " running cells write their checkpoints (a second Ctrl-C kills them)");
    } else if (g_signals > 1 && stops_sent == 1) {
      for (const Launch& l : running) kill(l.pid, SIGKILL);
      stops_sent = 2;
    }
    // reap the cells that ended
    for (std::size_t k = 0; k < running.size();) {
      int ws = 0;
      const pid_t p = waitpid(running[k].pid, &ws, WNOHANG);
      if (p != running[k].pid) {
        ++k;
        continue;
      }
      const SweepCell& c = cells[running[k].cell];
      const std::string name = "cell " + std::to_string(c.index) + " (" + c.run_dir + ")";
      if (running[k].slimming) {
        const int status = finish_slim(dir, c, running[k], ws);
        if (status == 0) {
          ++r.slimmed;
        } else if (!is_stop_status(status)) {
          ++r.slim_failed;
          say("sweep: " + name + " is done but its slim failed (exit " + std::to_string(status) +
              "; the full checkpoint is kept): " + last_line(cell_log_path(dir, c)));
        }
        running.erase(running.begin() + static_cast<long>(k));
        continue;
      }
      const int status = finish_cell(dir, c, running[k], ws);
      if (status == 0) {
        done[running[k].cell] = true;
        ++r.done;
        if (o.slim) slim_todo.push_back(running[k].cell);
      } else if (is_stop_status(status)) {
        if (stops_sent == 0)  // stopped by someone else's signal: pending, like status says
          say("sweep: " + name + " was stopped with its checkpoint; it resumes next time");
      } else {
        ++r.failed;
        say("sweep: " + name + " failed (exit " + std::to_string(status) +
            "): " + last_line(cell_log_path(dir, c)));
      }
      running.erase(running.begin() + static_cast<long>(k));
    }
    draw(false);
    std::this_thread::sleep_for(std::chrono::duration<double>(o.poll_seconds));
  }
  draw(true);
  if (tty) std::fputc('\n', o.out);
  restore({SIGINT, SIGTERM});
  r.pending = static_cast<int>(cells.size()) - r.done - r.failed;
  if (g_signals > 0) r.stopped_by = g_signal;
  return r;
}

namespace {

// Slims done cell c in the foreground; returns the slim's status. A terminal's Ctrl-C
// reaches the slim too (one process group) and stops it, which leaves the full checkpoint;
// SIGTERM or Slurm's SIGUSR1 to this process alone waits for the slim to end.
int slim_foreground(const std::string& dir, const SweepCell& c, const std::string& loadkit,
                    std::FILE* out) {
  Launch l;
  if (!start_slim(dir, c, loadkit, /*own_group=*/false, &l))
    throw SweepError("cell " + std::to_string(c.index) + " (" + c.run_dir +
                     ") is running elsewhere (" + cell_lock_path(dir, c) + " is held)");
  install({SIGINT, SIGTERM, SIGUSR1});
  int ws = 0;
  while (true) {
    const pid_t p = waitpid(l.pid, &ws, 0);
    if (p == l.pid || (p < 0 && errno != EINTR)) break;
  }
  restore({SIGINT, SIGTERM, SIGUSR1});
  const int status = finish_slim(dir, c, l, ws);
  if (status == 0)
    std::fprintf(out, "loadkit sweep: cell %d (%s): %s\n", c.index, c.run_dir.c_str(),
                 last_line(cell_log_path(dir, c)).c_str());
  else
    std::fprintf(out,
                 "loadkit sweep: cell %d (%s) is done but its slim failed with status %d (the "
                 "full checkpoint is kept): %s\n",
                 c.index, c.run_dir.c_str(), status, last_line(cell_log_path(dir, c)).c_str());
  return status;
}

}  // namespace

int run_cell_foreground(const std::string& dir, const SweepCell& c, const std::string& loadkit,
                        std::FILE* out, bool slim, int threads) {
  const CellStatus s = cell_status(dir, c);
  if (s.state == CellState::kDone) {
    std::fprintf(out, "loadkit sweep: cell %d (%s) is done already\n", c.index, c.run_dir.c_str());
    return slim && needs_slim(s) ? slim_foreground(dir, c, loadkit, out) : 0;
  }
  const bool slurm = std::getenv("SLURM_JOB_ID") != nullptr;
  install({SIGINT, SIGTERM, SIGUSR1});
  Launch l;
  // same process group: a terminal's Ctrl-C and Slurm's signals reach the cell directly
  const char* slurm_cpus = std::getenv("SLURM_CPUS_PER_TASK");
  const int allocated = slurm_cpus != nullptr ? thread_count(slurm_cpus) : 0;
  if (!start_cell(dir, c, loadkit, cell_threads(c, threads, 1, allocated), /*own_group=*/false,
                  &l)) {
    restore({SIGINT, SIGTERM, SIGUSR1});
    throw SweepError("cell " + std::to_string(c.index) + " (" + c.run_dir +
                     ") is running elsewhere (" + cell_lock_path(dir, c) + " is held)");
  }
  std::fprintf(out, "loadkit sweep: cell %d (%s) %s at %s\n", c.index, c.run_dir.c_str(),
               s.resumable ? "resumes" : "starts", timestamp().c_str());
  std::fflush(out);
  bool requeue = false, forwarded = false;
  int ws = 0;
  while (true) {
    const pid_t p = waitpid(l.pid, &ws, 0);
    if (p == l.pid) break;
    if (p < 0 && errno != EINTR) break;
    // Slurm signals every process of the job on cancel, requeue and preemption: only its
    // time-limit warning (SIGUSR1, to the batch shell alone) and, outside Slurm, SIGTERM
    // are passed on, so the cell never sees two (the second would end it at once).
    if (g_signals > 0 && !forwarded) {
      const int sig = g_signal;
      if (sig == SIGUSR1) requeue = slurm;
      if (sig == SIGUSR1 || (sig == SIGTERM && !slurm)) kill(l.pid, SIGTERM);
      forwarded = true;
    }
  }
  restore({SIGINT, SIGTERM, SIGUSR1});
  const int status = finish_cell(dir, c, l, ws);
  if (status == 0) {
    std::fprintf(out, "loadkit sweep: cell %d (%s) done\n", c.index, c.run_dir.c_str());
    return slim ? slim_foreground(dir, c, loadkit, out) : 0;
  }
  if (requeue && is_stop_status(status)) {
    // the checkpoint is written: back into the queue, to resume from it
    std::fprintf(out, "loadkit sweep: cell %d stopped before the time limit; requeued\n", c.index);
    std::fflush(out);
    const std::string job = std::getenv("SLURM_JOB_ID");
    const pid_t p = fork();
    if (p == 0) {
      execlp("scontrol", "scontrol", "requeue", job.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    int rs = 0;
    while (p > 0 && waitpid(p, &rs, 0) < 0 && errno == EINTR) {
    }
    return p > 0 && decode(rs) == 0 ? 0 : status;
  }
  std::fprintf(out, "loadkit sweep: cell %d (%s) ended with status %d: %s\n", c.index,
               c.run_dir.c_str(), status, last_line(cell_log_path(dir, c)).c_str());
  return status;
}

}  // namespace agent
