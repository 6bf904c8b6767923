// cli/commands.h: the one parser of --task values, so every command refuses an unknown
// task with the same message, and the one --layout flag.
#include "cli/commands.h"
#include "cli/number_flags.h"

namespace cli {

kitchen::TaskId parse_task_or_throw(const std::string& name, bool allow_all) {
  kitchen::TaskId t;
  if (!kitchen::parse_task(name, &t))
    throw Error("unknown task '" + name + "' (expected " + (allow_all ? "all or " : "") +
                "one of: " + kitchen::task_list() + ")");
  return t;
}

void add_layout_option(CLI::App* cmd, int* layout) {
  cmd->add_option("--layout", *layout,
                  "The kitchen's layout (docs/kitchen.md): 2 puts the knife on the dining table, "
                  "1 on the NE counter (the runs made before layouts were numbered)")
      ->capture_default_str()
      ->check(integer(kitchen::kFirstLayout, kitchen::kLatestLayout));
}

}  // namespace cli
