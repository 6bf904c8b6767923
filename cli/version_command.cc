#include <cstdio>

#include "cli/commands.h"
#include "engine/fingerprint.h"

namespace cli {

void add_version_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("version", "Print the version and the build fingerprint");
  cmd->callback([] { std::fputs(engine::describe(engine::build_fingerprint()).c_str(), stdout); });
}

}  // namespace cli
