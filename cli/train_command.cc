// `loadkit train`: train one agent on one task, or continue a killed/finished run.
//
//   loadkit train --task fill-cup --agent load --seed 1 --steps 500000 --preset compact
//                 --out runs/fill-cup-load-1 [--eval-every 25000 --eval-frames 5000]
//   loadkit train --protocol results --task toast-bread --agent load   # docs/results.md's
//                                                                       # settings
//                                                                       (agent/protocol.h)
//   loadkit train --resume runs/fill-cup-load-1 [--steps 1000000]   # to a longer budget
//
// Writes config.txt, metrics.csv (a row per evaluation), checkpoint.bin (atomic) and
// summary.txt into --out; prints a progress bar on a TTY, periodic lines otherwise, and a
// final summary line. SIGINT/SIGTERM stop it with a checkpoint at the current step (exit
// status 128 + the signal); --resume continues from there. See agent/train.h, docs/agent.md.
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>

#include "agent/train.h"
#include "cli/commands.h"
#include "engine/fingerprint.h"

namespace cli {

void add_train_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("train", "Train an agent on a kitchen task (resumable)");
  struct Opts {
    agent::TrainConfig c;
    std::string resume;
    bool quiet = false;
    bool new_episode_log = false;
  };
  auto o = std::make_shared<Opts>();
  o->c.out = "";
  add_train_config_options(cmd, o->c);
  add_train_budget_options(cmd, o->c);
  cmd->add_option("--out", o->c.out, "Run directory (default runs/TASK-AGENT-SEED)")
      ->check(non_empty());
  cmd->add_option("--resume", o->resume, "Continue the run in this directory")->check(non_empty());
  cmd->add_flag("--quiet", o->quiet, "No progress output");
  cmd->add_flag("--new-episode-log", o->new_episode_log,
                "With --resume: the run's episodes.bin is lost, start a new one at the checkpoint");
  cmd->callback([o, cmd] {
    agent::TrainResult r;
    o->c.progress = !o->quiet;
    agent::install_stop_signals();  // Ctrl-C / kill: checkpoint at the current step, exit
    if (!o->resume.empty()) {
      // --steps with --resume: continue to a longer (or the same) budget
      const std::uint64_t steps = cmd->get_option("--steps")->count() > 0 ? o->c.steps : 0;
      try {
        r = agent::resume(o->resume, {}, steps, o->c.progress, o->c.threads, o->new_episode_log);
      } catch (const std::invalid_argument& e) {
        throw Error(e.what());
      }
      o->c.out = o->resume;
    } else {
      if (o->new_episode_log) throw Error("--new-episode-log needs --resume");
      if (o->c.out.empty())
        o->c.out = "runs/" + o->c.task + "-" + o->c.agent + "-" + std::to_string(o->c.seed);
      apply_train_protocol(cmd, o->c);
      try {
        agent::validate(o->c);
      } catch (const std::invalid_argument& e) {
        throw Error(e.what());
      }
      r = agent::train(o->c);
    }
    if (r.stopped_by != 0)
      throw Exit(128 + r.stopped_by, std::string("stopped by ") +
                                         (r.stopped_by == SIGINT ? "SIGINT" : "SIGTERM") +
                                         " at step " + std::to_string(r.steps) +
                                         ", checkpoint written: continue with "
                                         "loadkit train --resume " +
                                         o->c.out);
    std::printf(
        "done: %llu steps, %llu episodes (%llu successful), %llu updates, max eval success "
        "%.3f, final eval success %.3f, %.0f s training, weights %s -> %s\n",
        static_cast<unsigned long long>(r.steps), static_cast<unsigned long long>(r.episodes),
        static_cast<unsigned long long>(r.successes), static_cast<unsigned long long>(r.updates),
        r.max_eval_success, r.last_eval_success, r.seconds, engine::hex64(r.weights_hash).c_str(),
        o->c.out.c_str());
  });
}

}  // namespace cli
