// `loadkit probe`: the linear probe of a frozen object encoder (agent/probe.h).
#include "cli/commands.h"

namespace cli {

void add_probe_command(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("probe", "Linear probe of an object encoder (in progress)");
  sub->callback([] { throw Error("probe: not implemented yet"); });
}

}  // namespace cli
