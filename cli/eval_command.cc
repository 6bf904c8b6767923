// `loadkit eval`: evaluate a run checkpoint with epsilon-greedy actions (paper: 0.1).
//
//   loadkit eval --checkpoint runs/fill-cup-load-1/checkpoint.bin --episodes 20
//   loadkit eval --checkpoint runs/x/checkpoint.bin --episodes 200 --stages   # where they stop
//
// Prints the success rate and mean return over the finished episodes; --stages adds, per
// stage of the task's script, how often the policy's episodes reached its target, could
// do its interaction and did it (agent/explore_stats.h, as bench explore for epsilon = 1).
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
    bool stages = false;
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
  cmd->add_option(
         "--threads", o->threads,
         "Network threads (default: the cores this process may use; the results are the same)")
      ->check(integer(1, nets::kMaxThreads));
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->add_flag("--stages", o->stages,
                "Per script stage: how often its target was reachable, its interaction "
                "possible, done (agent/explore_stats.h)");
  cmd->callback([o] {
    agent::ExploreStats stats;
    const agent::EvalResult r = agent::evaluate_checkpoint(
        o->checkpoint, o->episodes, o->seed, o->epsilon, o->threads, o->stages ? &stats : nullptr);
    if (o->json) {
      engine::Json j;
      j["episodes"] = r.episodes;
      j["successes"] = r.successes;
      j["success_rate"] = engine::decimals(r.success_rate, 4);
      j["mean_return"] = engine::decimals(r.mean_return, 4);
      j["frames"] = r.frames;
      if (o->stages) {
        const engine::Json x = agent::explore_stats_json(stats);
        for (const char* k : {"mean_visible", "mean_actions", "stages", "interactions"})
          j[k] = x[k];
      }
      std::printf("%s\n", engine::json_text(j).c_str());
    } else {
      std::printf("%llu episodes, success rate %.3f, mean return %.3f (%llu frames)\n",
                  static_cast<unsigned long long>(r.episodes), r.success_rate, r.mean_return,
                  static_cast<unsigned long long>(r.frames));
      if (o->stages) std::fputs(agent::explore_stages_text(stats).c_str(), stdout);
    }
  });
}

}  // namespace cli
