// `loadkit sweep run`: a sweep's cells on this machine, K at a time (agent/sweep_process.h).
//
//   loadkit sweep run sweeps/NAME [--jobs K]     # default: one cell per usable core
//   loadkit sweep run sweeps/NAME --jobs 1 --threads 2   # learner threads per cell
//   loadkit sweep run sweeps/NAME --slim         # done cells keep a ~15 MB checkpoint
//
// Done cells are skipped, stopped ones resume from their checkpoints, failed ones run again.
// Ctrl-C stops the running cells with their checkpoints (exit status 130); the next
// `sweep run` continues them. Exit status 1 when a cell failed (the others still ran).
#include <csignal>
#include <cstdio>
#include <memory>

#include "agent/sweep_process.h"
#include "agent/sweep_status.h"
#include "cli/commands.h"
#include "cli/sweep_cells.h"
#include "nets/thread_pool.h"

namespace cli {

void add_sweep_run_command(CLI::App& sweep) {
  auto* cmd = sweep.add_subcommand("run", "Run a sweep's cells on this machine");
  struct Opts {
    std::string dir;
    int jobs = 0;
    int threads = 0;
    bool slim = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("sweep", o->dir, "Sweep directory (loadkit sweep plan --out)")->required();
  cmd->add_option("--jobs", o->jobs, "Cells at once (default: one per usable core)");
  cmd->add_option("--threads", o->threads,
                  "Learner threads per cell (default: the plan's --threads, else the usable "
                  "cores divided among the cells at once; the results are the same)")
      ->check(integer(1, nets::kMaxThreads));
  cmd->add_flag("--slim", o->slim,
                "Replace each done cell's checkpoint by its slim copy (loadkit slim: no replay "
                "buffers, rebuilt from episodes.bin when needed)");
  cmd->callback([o, cmd] {
    // a bound on K: more processes than this would only contend for the same cores
    constexpr int kMaxJobs = 1024;
    const int jobs = cmd->count("--jobs") == 0 ? nets::usable_cpus() : o->jobs;
    if (jobs < 1 || jobs > kMaxJobs)
      throw Error("--jobs must lie in [1, " + std::to_string(kMaxJobs) + "]");
    const std::vector<agent::SweepCell> cells = load_sweep(o->dir);
    for (const agent::SweepCell& c : cells) agent::check_cell_dir(o->dir, c);  // before output
    agent::SweepRunOptions opts;
    opts.loadkit = loadkit_binary();
    opts.jobs = jobs;
    opts.threads = o->threads;
    opts.slim = o->slim;
    std::fprintf(stderr, "sweep %s: %zu cells, %d at a time\n", o->dir.c_str(), cells.size(), jobs);
    const agent::SweepRunResult r = agent::run_sweep(o->dir, cells, opts);
    if (r.stopped_by != 0)
      throw Exit(128 + r.stopped_by, std::string("sweep stopped by ") +
                                         (r.stopped_by == SIGINT ? "SIGINT" : "SIGTERM") + ": " +
                                         std::to_string(r.done) +
                                         " cells done, the others resume with "
                                         "loadkit sweep run " +
                                         o->dir);
    if (r.failed > 0)
      throw Error(std::to_string(r.failed) + " of " + std::to_string(cells.size()) +
                  " cells failed (their logs: loadkit sweep status " + o->dir + ")");
    if (r.slim_failed > 0)
      throw Error(std::to_string(r.slim_failed) +
                  " done cells could not be slimmed and keep their full checkpoints (the "
                  "reason is at the end of each one's log)");
    if (r.busy > 0)
      throw Exit(1, std::to_string(r.busy) + " cells were running elsewhere and were skipped");
    std::printf("sweep %s: all %zu cells done%s; report: loadkit report %s\n", o->dir.c_str(),
                cells.size(),
                r.slimmed > 0 ? (", " + std::to_string(r.slimmed) + " slimmed").c_str() : "",
                o->dir.c_str());
  });
}

}  // namespace cli
