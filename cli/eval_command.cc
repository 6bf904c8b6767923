// `loadkit eval`: evaluate a run checkpoint with epsilon-greedy actions (paper: 0.1).
//
//   loadkit eval --checkpoint runs/fill-cup-load-1/checkpoint.bin --episodes 20
//
// Prints the success rate and mean return over the finished episodes.
#include <cstdio>
#include <memory>
#include <string>

#include "agent/evaluation.h"
#include "cli/commands.h"
#include "engine/json.h"
#include "nets/thread_pool.h"

namespace cli {

void add_eval_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval", "Evaluate a training checkpoint");
  struct Opts {
    std::string checkpoint;
    std::uint64_t episodes = 20, seed = 12345;
    float epsilon = 0.1f;
    bool json = false;
    int threads = nets::default_threads();
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--checkpoint", o->checkpoint, "A run's checkpoint.bin")->required();
  // the ranges are evaluate_checkpoint's own; checked here too so a bad flag fails before
  // the checkpoint is read
  cmd->add_option("--episodes", o->episodes, "Episodes to run")->check(integer(1, 1000000));
  cmd->add_option("--seed", o->seed, "Evaluation seed");
  cmd->add_option("--epsilon", o->epsilon, "Exploration during evaluation (paper: 0.1)")
      ->check(real(0, 1));
  cmd->add_option("--threads", o->threads,
                  "Network threads (default: the machine's cores; the results are the same)")
      ->check(integer(1, nets::kMaxThreads));
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->callback([o] {
    const agent::EvalResult r =
        agent::evaluate_checkpoint(o->checkpoint, o->episodes, o->seed, o->epsilon, o->threads);
    if (o->json) {
      engine::Json j;
      j["episodes"] = r.episodes;
      j["successes"] = r.successes;
      j["success_rate"] = engine::decimals(r.success_rate, 4);
      j["mean_return"] = engine::decimals(r.mean_return, 4);
      j["frames"] = r.frames;
      std::printf("%s\n", engine::json_text(j).c_str());
    } else {
      std::printf("%llu episodes, success rate %.3f, mean return %.3f (%llu frames)\n",
                  static_cast<unsigned long long>(r.episodes), r.success_rate, r.mean_return,
                  static_cast<unsigned long long>(r.frames));
    }
  });
}

}  // namespace cli
