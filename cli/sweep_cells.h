// The sweep commands' shared reading of a sweep: its manifest, each cell's train command
// parsed by the options `loadkit train` has (so the manifest cannot name a flag that train
// would refuse), and the config.txt that command writes.
//
//   std::vector<agent::SweepCell> cells = cli::load_sweep("sweeps/x");  // or cli::Error
//   agent::TrainConfig c = cli::parse_train_args({"--task", "fill-cup", "--steps", "100"});
#pragma once

#include <string>
#include <vector>

#include "agent/sweep_manifest.h"
#include "agent/train_config.h"

namespace cli {

// `loadkit train ARGS` as train parses and validates them; throws agent::SweepError.
agent::TrainConfig parse_train_args(const std::vector<std::string>& args);
// Sets each cell's expected_config and steps from its train command; `where` prefixes
// messages (the manifest's path).
void fill_cell_configs(std::vector<agent::SweepCell>& cells, const std::string& where);
// read_manifest + fill_cell_configs.
std::vector<agent::SweepCell> load_sweep(const std::string& sweep_dir);
// Absolute path of the running loadkit binary (/proc/self/exe), for the cells to run.
std::string loadkit_binary();

}  // namespace cli
