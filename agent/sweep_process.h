// Running a sweep's cells as `loadkit train` processes: K at a time on this machine
// (`loadkit sweep run`), or one in the foreground of a Slurm array task (`loadkit sweep cell`).
//
//   agent::SweepRunOptions o;  o.loadkit = "/abs/path/loadkit";  o.jobs = 2;
//   agent::SweepRunResult r = agent::run_sweep("sweeps/x", cells, o);  // cells as read
//   int status = agent::run_cell_foreground("sweeps/x", cells[3], o.loadkit);
//
// A cell starts as `loadkit train ARGS` or, when its run directory has a checkpoint, as
// `loadkit train --resume RUN_DIR`, either with `--threads N` (cell_threads); its output is
// appended to logs/NAME.log and its exit status recorded in logs/NAME.exit (agent/sweep_status.h).
// run_sweep catches SIGINT and SIGTERM: the running cells get SIGTERM (each writes its checkpoint
// at the current step, agent/train.h) and no new cell starts; a second signal kills them (their
// previous checkpoint stays). run_cell_foreground turns SIGUSR1 (Slurm's warning before the time
// limit, sweep.sbatch) into SIGTERM to the cell and then `scontrol requeue $SLURM_JOB_ID`.
//
// With `slim`, a done cell's checkpoint is then replaced by its slim copy (`loadkit slim
// RUN_DIR`, its output in the cell's log): ~15 MB instead of the 1-3 GB of the replay and
// SIL buffers, and still resumable and readable by eval, record and probe (the buffers are
// rebuilt from episodes.bin; agent/slim_checkpoint.h). Done cells of an earlier run without
// it are slimmed too; logs/NAME.slim records each, so none is slimmed twice. A slim that
// fails leaves the full checkpoint in place and is reported.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "agent/sweep_manifest.h"

namespace agent {

struct SweepRunOptions {
  std::string loadkit;      // absolute path of the loadkit binary the cells run
  int jobs = 1;             // cells at once
  int threads = 0;          // learner threads per cell; 0: cell_threads' default
  std::FILE* out = stderr;  // progress line and messages
  double poll_seconds = 0.2;
  bool slim = false;  // slim each done cell's checkpoint (above)
};

struct SweepRunResult {
  int done = 0;         // cells done (this time or before)
  int failed = 0;       // cells whose attempt failed this time
  int busy = 0;         // cells skipped because another process runs them
  int pending = 0;      // cells not finished (stopped, or never started)
  int stopped_by = 0;   // the signal that stopped the sweep, else 0
  int slimmed = 0;      // done cells whose checkpoint was slimmed this time
  int slim_failed = 0;  // ... whose slim failed (their full checkpoint stays)
};

// Runs every cell of `cells` that is not done (failed ones again), opts.jobs at a time, and
// returns when all have ended or a signal stopped them. Throws SweepError for a cell
// directory that holds another run before starting anything.
SweepRunResult run_sweep(const std::string& sweep_dir, const std::vector<SweepCell>& cells,
                         const SweepRunOptions& opts);

// Runs one cell to its end (or stop) in the foreground, then with `slim` slims it; returns
// its exit status (0 when it was already done, or when it stopped on SIGUSR1 and requeued
// itself; a failed slim's status otherwise).
// threads: as SweepRunOptions::threads (one cell at a time).
int run_cell_foreground(const std::string& sweep_dir, const SweepCell& cell,
                        const std::string& loadkit, std::FILE* out = stdout, bool slim = false,
                        int threads = 0);

// The learner threads a cell's `loadkit train` gets, passed as --threads on every start and
// resume (a checkpoint does not keep it): `threads` when above 0; else the --threads of the
// cell's planned command, if it has one; else `allocated` (a Slurm cell's
// SLURM_CPUS_PER_TASK) when above 0; else the usable CPUs (nets::usable_cpus) shared among
// `jobs` cells at once, at least 1. Train's own default is every usable CPU: `jobs` cells
// each taking them all would wait on each other's cores, and on a Slurm node without CPU
// binding the affinity mask is the whole node.
int cell_threads(const SweepCell& cell, int threads, int jobs, int allocated = 0);

}  // namespace agent
