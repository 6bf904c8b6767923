// `loadkit sweep slurm`: submits a sweep's unfinished cells as one Slurm job array of
// sweep.sbatch and a report job that runs after it; `loadkit sweep cell`: what each array
// task runs (one cell, started or resumed, agent/sweep_process.h).
//
//   loadkit sweep slurm sweeps/NAME [--partition P] [--time HH:MM:SS] [--max-parallel K]
//                      [--cpus-per-task C] [--mem SIZE] [--slim]
//   loadkit sweep cell sweeps/NAME INDEX [--slim]
//
// Submitting again (after the cluster went down, say) submits the cells not done yet;
// each resumes from its checkpoint. Job output goes to NAME/logs/ (docs/sweeps.md).
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iterator>
#include <memory>

#include "agent/sweep_process.h"
#include "agent/sweep_status.h"
#include "cli/commands.h"
#include "cli/sweep_cells.h"
#include "nets/thread_pool.h"

namespace cli {

namespace {

// The first executable `name` on $PATH, or "".
std::string find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    std::size_t end = dirs.find(':', start);
    if (end == std::string::npos) end = dirs.size();
    const std::string d = dirs.substr(start, end - start);
    const std::string p = (d.empty() ? "." : d) + "/" + name;
    if (access(p.c_str(), X_OK) == 0) return p;
    start = end + 1;
  }
  return "";
}

// Runs argv, returns its stdout; throws Error naming the command and its status.
std::string run_capture(const std::vector<std::string>& args) {
  int fds[2];
  if (pipe(fds) != 0) throw Error("pipe failed");
  std::vector<std::string> a = args;
  std::vector<char*> argv;
  for (std::string& s : a) argv.push_back(&s[0]);
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw Error("fork failed");
  if (pid == 0) {
    dup2(fds[1], 1);
    close(fds[0]);
    close(fds[1]);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(fds[1]);
  std::string out;
  char buf[512];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof buf)) > 0 || (n < 0 && errno == EINTR))
    if (n > 0) out.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int ws = 0;
  while (waitpid(pid, &ws, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(ws) || WEXITSTATUS(ws) != 0)
    throw Error(args[0] + " failed (status " +
                std::to_string(WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws)) +
                "; its message is above)");
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

// "0,2-4,7" from ascending indices
std::string index_ranges(const std::vector<int>& ix) {
  std::string s;
  for (std::size_t i = 0; i < ix.size();) {
    std::size_t j = i;
    while (j + 1 < ix.size() && ix[j + 1] == ix[j] + 1) ++j;
    if (!s.empty()) s += ",";
    s += std::to_string(ix[i]);
    if (j > i) s += "-" + std::to_string(ix[j]);
    i = j + 1;
  }
  return s;
}

std::string absolute(const std::string& dir) {
  char buf[PATH_MAX];
  if (realpath(dir.c_str(), buf) == nullptr) throw Error("cannot resolve " + dir);
  return buf;
}

}  // namespace

void add_sweep_slurm_command(CLI::App& sweep) {
  auto* cmd = sweep.add_subcommand("slurm", "Submit a sweep as a Slurm job array + report job");
  struct Opts {
    std::string dir, partition, time, mem;
    int max_parallel = 0, cpus = 1;
    bool slim = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("sweep", o->dir, "Sweep directory")->required();
  cmd->add_option("--partition", o->partition, "Slurm partition (default: the cluster's)");
  cmd->add_option("--time", o->time, "Time limit per array task, HH:MM:SS or D-HH:MM:SS");
  cmd->add_option("--max-parallel", o->max_parallel, "Array tasks running at once (%K)");
  cmd->add_option("--cpus-per-task", o->cpus, "CPUs per cell (default 1)");
  cmd->add_option("--mem", o->mem,
                  "Memory per cell (e.g. 8G; a compact pixel agent's replay alone is ~3 GB)");
  cmd->add_flag("--slim", o->slim,
                "Each array task slims its cell's checkpoint when the cell is done (loadkit "
                "sweep cell --slim)");
  cmd->callback([o] {
    if (o->max_parallel < 0 || o->cpus < 1)
      throw Error("--max-parallel must be >= 0 and --cpus-per-task >= 1");
    for (const std::string* v : {&o->partition, &o->time, &o->mem})
      if (!v->empty() && !agent::is_safe_token(*v))
        throw Error("'" + *v + "' is not a Slurm option value (letters, digits, ._+-=,:/)");
    const std::vector<agent::SweepCell> cells = load_sweep(o->dir);
    std::vector<int> todo;
    for (const agent::SweepCell& c : cells) {
      const agent::CellStatus s = agent::cell_status(o->dir, c);
      // with --slim, a done cell with a full checkpoint gets an array task that slims it
      if (s.state != agent::CellState::kDone || (o->slim && agent::needs_slim(s)))
        todo.push_back(c.index);
    }
    if (todo.empty()) {
      std::printf("all %zu cells of %s are done: nothing submitted (report: loadkit report %s)\n",
                  cells.size(), o->dir.c_str(), o->dir.c_str());
      return;
    }
    const std::string sbatch = find_on_path("sbatch");
    if (sbatch.empty())
      throw Error(
          "sbatch not found on PATH: submit from a Slurm login node, or run the sweep "
          "here with loadkit sweep run " +
          o->dir);
    const std::string dir = absolute(o->dir);
    if (o->slim) {
      std::ifstream in(dir + "/sweep.sbatch");
      const std::string text((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
      if (text.find("\"$@\"") == std::string::npos)
        throw Error(o->dir +
                    "/sweep.sbatch passes no arguments to loadkit sweep cell (an older loadkit "
                    "wrote it): end its exec line with \"$@\", or plan into a new directory");
    }
    std::vector<std::string> common = {sbatch, "--parsable", "--chdir=" + dir};
    if (!o->partition.empty()) common.push_back("--partition=" + o->partition);
    if (!o->time.empty()) common.push_back("--time=" + o->time);
    std::vector<std::string> array = common;
    std::string spec = index_ranges(todo);
    if (o->max_parallel > 0) spec += "%" + std::to_string(o->max_parallel);
    array.push_back("--array=" + spec);
    array.push_back("--cpus-per-task=" + std::to_string(o->cpus));
    if (!o->mem.empty()) array.push_back("--mem=" + o->mem);
    array.push_back(dir + "/sweep.sbatch");
    if (o->slim) array.push_back("--slim");
    std::string array_id = run_capture(array);
    array_id = array_id.substr(0, array_id.find(';'));  // --parsable: "ID" or "ID;CLUSTER"
    // the report over whatever the cells reached, once every array task has ended
    std::vector<std::string> report = common;
    report.insert(report.end(), {"--dependency=afterany:" + array_id, "--job-name=loadkit-report",
                                 "--output=logs/slurm-report-%j.out", "--ntasks=1",
                                 "--wrap=exec " + loadkit_binary() + " report . --out report"});
    std::string report_id = run_capture(report);
    report_id = report_id.substr(0, report_id.find(';'));
    const std::time_t t = std::time(nullptr);
    char when[32];
    std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&t));
    std::ofstream(o->dir + "/logs/submissions.txt", std::ios::app)
        << when << "\tarray " << array_id << " cells " << spec << "\treport " << report_id << "\n";
    std::printf(
        "submitted job array %s (%zu of %zu cells: %s) and report job %s (after the array); "
        "output in %s/logs/, state: loadkit sweep status %s\n",
        array_id.c_str(), todo.size(), cells.size(), spec.c_str(), report_id.c_str(),
        o->dir.c_str(), o->dir.c_str());
  });

  auto* cell = sweep.add_subcommand("cell", "Run one cell of a sweep (what an array task runs)");
  struct CellOpts {
    std::string dir;
    int index = -1;
    int threads = 0;
    bool slim = false;
  };
  auto co = std::make_shared<CellOpts>();
  cell->add_option("sweep", co->dir, "Sweep directory")->required();
  cell->add_option("index", co->index, "Cell index (manifest.tsv's first column)")->required();
  cell->add_flag("--slim", co->slim,
                 "When the cell is done, replace its checkpoint by its slim copy (loadkit slim)");
  cell->add_option("--threads", co->threads,
                   "Learner threads (default: the plan's --threads, else SLURM_CPUS_PER_TASK, "
                   "else the usable cores)")
      ->check(integer(1, nets::kMaxThreads));
  cell->callback([co] {
    const std::vector<agent::SweepCell> cells = load_sweep(co->dir);
    if (co->index < 0 || co->index >= static_cast<int>(cells.size()))
      throw Error("cell " + std::to_string(co->index) + " is not in " + co->dir + " (it has " +
                  std::to_string(cells.size()) + " cells)");
    const int status =
        agent::run_cell_foreground(co->dir, cells[static_cast<std::size_t>(co->index)],
                                   loadkit_binary(), stdout, co->slim, co->threads);
    if (status != 0)
      throw Exit(status, "cell " + std::to_string(co->index) + " ended with status " +
                             std::to_string(status));
  });
}

}  // namespace cli
