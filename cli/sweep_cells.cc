// cli/sweep_cells.h: a sweep's cells with their train commands parsed.
#include "cli/sweep_cells.h"

#include <climits>
#include <cstdlib>
#include <stdexcept>

#include "cli/commands.h"

namespace cli {

agent::TrainConfig parse_train_args(const std::vector<std::string>& args) {
  CLI::App app{"loadkit train"};
  agent::TrainConfig c;
  add_train_config_options(&app, c);
  add_train_budget_options(&app, c);
  app.add_option("--out", c.out, "Run directory");
  std::vector<std::string> rev(args.rbegin(), args.rend());  // CLI11 takes them reversed
  try {
    app.parse(rev);
    apply_train_protocol(&app, c);  // as `loadkit train` does after parsing
  } catch (const CLI::ParseError& e) {
    throw agent::SweepError(std::string("train refuses the command: ") + e.what());
  } catch (const Error& e) {
    throw agent::SweepError(e.what());
  }
  try {
    agent::validate(c);
  } catch (const std::invalid_argument& e) {
    throw agent::SweepError(e.what());
  }
  return c;
}

void fill_cell_configs(std::vector<agent::SweepCell>& cells, const std::string& where) {
  for (agent::SweepCell& cell : cells) {
    agent::TrainConfig c;
    try {
      c = parse_train_args(cell.train_args);
    } catch (const agent::SweepError& e) {
      throw agent::SweepError(where + "cell " + std::to_string(cell.index) + ": " + e.what());
    }
    if (c.update_every == 0) c.update_every = agent::default_update_every(c.preset);  // as train
    cell.expected_config = agent::config_text(c);
    cell.steps = c.steps;
  }
}

std::vector<agent::SweepCell> load_sweep(const std::string& dir) {
  std::vector<agent::SweepCell> cells = agent::read_manifest(dir);
  fill_cell_configs(cells, dir + "/manifest.tsv: ");
  return cells;
}

std::string loadkit_binary() {
  char buf[PATH_MAX];
  if (realpath("/proc/self/exe", buf) == nullptr)
    throw Error("cannot find the loadkit binary (/proc/self/exe)");
  return buf;
}

}  // namespace cli
