// `loadkit slim`: a run's resumable state without its replay and SIL buffers' contents,
// small enough to keep (commit, copy to another machine) where the ~3 GB checkpoint is not.
//
//   loadkit slim runs/fill-cup-load-1 --out keep/fill-cup-load-1   # a resumable copy
//   loadkit train --resume keep/fill-cup-load-1                     # rebuilds the buffers
//   loadkit slim runs/fill-cup-load-1                               # shrink in place
//
// The experience memory is rebuilt by re-simulating the run's logged training episodes
// (episodes.bin); slim checks that it is, before writing (agent/train.h slim_checkpoint).
#include <cstdio>
#include <memory>
#include <string>

#include "agent/slim_checkpoint.h"
#include "cli/commands.h"

namespace cli {

void add_slim_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "slim",
      "Copy a run's checkpoint without its replay and SIL buffers (rebuilt from episodes.bin "
      "on resume)");
  struct Opts {
    std::string run, out;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("run", o->run, "Run directory (checkpoint.bin, episodes.bin, ...)")->required();
  cmd->add_option("--out", o->out, "Directory of the slim copy (default: the run, in place)")
      ->check(non_empty());
  cmd->callback([o] {
    const std::string out = o->out.empty() ? o->run : o->out;
    const agent::SlimResult r = agent::slim_checkpoint(o->run, out);
    // a torn tail after a kill is not copied, as resume cuts it: said in one line
    if (!r.log_note.empty()) std::fprintf(stderr, "slim: %s\n", r.log_note.c_str());
    std::printf(
        "slim: step %llu, %llu logged episodes; checkpoint %.1f MB -> %.1f MB; the log rebuilt "
        "the replay and SIL buffers in %.0f s -> %s\n",
        static_cast<unsigned long long>(r.step), static_cast<unsigned long long>(r.episodes),
        r.full_bytes / 1e6, r.slim_bytes / 1e6, r.rebuild_seconds, out.c_str());
  });
}

}  // namespace cli
