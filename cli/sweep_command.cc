// `loadkit sweep`: the task x agent x seed matrix of training runs (docs/sweeps.md).
//
//   loadkit sweep plan --tasks fill-cup,toast-bread --agents all --seeds 1-5 [train flags]
//                      --out sweeps/NAME
//   loadkit sweep run sweeps/NAME [--jobs K]       # on this machine
//   loadkit sweep slurm sweeps/NAME [--partition P --time HH:MM:SS --max-parallel K]
//   loadkit sweep status sweeps/NAME [--json]
//   loadkit report sweeps/NAME                     # tables and plots of the whole matrix
#include "cli/commands.h"

namespace cli {

void add_sweep_command(CLI::App& app) {
  CLI::App* sweep = app.add_subcommand("sweep", "Plan and run a task x agent x seed sweep");
  sweep->require_subcommand(1);
  add_sweep_plan_command(*sweep);
  add_sweep_run_command(*sweep);
  add_sweep_status_command(*sweep);
  add_sweep_slurm_command(*sweep);
}

}  // namespace cli
