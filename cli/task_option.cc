// cli/commands.h: the one parser of --task values, so every command refuses an unknown
// task with the same message.
#include "cli/commands.h"

namespace cli {

kitchen::TaskId parse_task_or_throw(const std::string& name, bool allow_all) {
  kitchen::TaskId t;
  if (!kitchen::parse_task(name, &t))
    throw Error("unknown task '" + name + "' (expected " + (allow_all ? "all or " : "") +
                "one of: " + kitchen::task_list() + ")");
  return t;
}

}  // namespace cli
