// `loadkit sweep status`: one line per cell (state, step of its last evaluation, that
// evaluation's success rate), or the same as JSON (agent/sweep_status.h).
//
//   loadkit sweep status sweeps/NAME [--json]
#include <cstdio>
#include <memory>

#include "agent/sweep_status.h"
#include "cli/commands.h"
#include "cli/sweep_cells.h"

namespace cli {

void add_sweep_status_command(CLI::App& sweep) {
  auto* cmd = sweep.add_subcommand("status", "The state of a sweep's cells");
  struct Opts {
    std::string dir;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("sweep", o->dir, "Sweep directory")->required();
  cmd->add_flag("--json", o->json, "JSON instead of a table");
  cmd->callback([o] {
    const std::vector<agent::SweepCell> cells = load_sweep(o->dir);
    std::vector<agent::CellStatus> st;
    for (const agent::SweepCell& c : cells) st.push_back(agent::cell_status(o->dir, c));
    const std::string text =
        o->json ? agent::status_json(cells, st) : agent::status_table(cells, st);
    std::fwrite(text.data(), 1, text.size(), stdout);
  });
}

}  // namespace cli
