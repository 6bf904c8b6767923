// `loadkit explain`: one episode of a trained agent, step by step, with the Q values it
// chose between, to see why a policy stalls (e.g. it repeats an action that fails).
//
//   loadkit explain --checkpoint runs/x/checkpoint.bin --seed 7 [--steps 500 --epsilon 0]
//                   [--csv steps.csv]
//
// Prints one line per step (action, target, ok or the failure, reward, Q of the action,
// best navigation and best interaction Q) and a summary: failed actions, the longest run
// of one repeated failing action, success. --csv writes the same table (tmp + rename).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "agent/policy.h"
#include "agent/serialize.h"
#include "cli/commands.h"
#include "kitchen/catalog.h"

namespace cli {
void add_explain_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("explain", "Play one episode of a checkpoint, showing Q values");
  struct Opts {
    std::string checkpoint, csv;
    std::uint64_t seed = 1;
    int steps = 500;
    float epsilon = 0.0f;
    bool quiet = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--checkpoint", o->checkpoint, "A run's checkpoint.bin")->required();
  cmd->add_option("--seed", o->seed, "Episode seed (kitchen reset and epsilon draws)");
  // the ranges are explain_episode's own; checked here too so a bad flag fails before the
  // checkpoint is read
  cmd->add_option("--steps", o->steps, "Step limit (the episode's own limit is 500)")
      ->check(integer(1, 1000000));
  cmd->add_option("--epsilon", o->epsilon, "Exploration (0: greedy)")->check(real(0, 1));
  cmd->add_option("--csv", o->csv, "Also write the steps as CSV")->check(non_empty());
  cmd->add_flag("--quiet", o->quiet, "Only the summary");
  cmd->callback([o] {
    std::unique_ptr<agent::CheckpointAgent> p = agent::load_checkpoint_agent(o->checkpoint);
    const std::vector<agent::ExplainedStep> steps =
        agent::explain_episode(*p, o->seed, o->steps, o->epsilon);
    std::string csv =
        "step,action,target,target_type,greedy,ok,failure,reward,q_action,best_nav,q_best_nav,"
        "best_interaction,q_best_interaction,visible\n";
    int failed = 0, run = 0, longest = 0, longest_end = -1, greedy = 0;
    double ret = 0.0;
    bool success = false;
    for (std::size_t t = 0; t < steps.size(); ++t) {
      const agent::ExplainedStep& e = steps[t];
      const char* type = e.target_id >= 0 ? kitchen::type_name(e.target_type) : "-";
      const kitchen::Action bi =
          agent::decode_action(e.best_interaction < 0 ? 0 : e.best_interaction);
      const std::string best_int =
          e.best_interaction < 0
              ? "-"
              : std::string(kitchen::action_type_name(bi.type)) + ":" + std::to_string(bi.target);
      const char* why = e.ok ? "ok" : kitchen::failure_name(e.failure);
      char line[512];
      std::snprintf(line, sizeof line, "%zu,%s,%d,%s,%d,%d,%s,%.2f,%.5f,%s,%.5f,%s,%.5f,%d\n", t,
                    kitchen::action_type_name(e.action.type),
                    e.target_id >= 0 ? e.action.target : -1, type, e.greedy ? 1 : 0, e.ok ? 1 : 0,
                    e.ok ? "" : why, e.reward, e.q_action,
                    kitchen::action_type_name(static_cast<std::uint8_t>(e.best_nav)), e.q_best_nav,
                    best_int.c_str(), e.q_best_interaction, e.visible);
      csv += line;
      if (!o->quiet)
        std::printf(
            "%4zu %-14s %-13s %-3s %-22s r %+.2f  Q %+.4f | nav %-11s %+.4f | int %-12s %+.4f\n", t,
            (std::string(kitchen::action_type_name(e.action.type)) +
             (e.target_id >= 0 ? ":" + std::to_string(e.action.target) : ""))
                .c_str(),
            type, e.greedy ? "" : "eps", why, e.reward, e.q_action,
            kitchen::action_type_name(static_cast<std::uint8_t>(e.best_nav)), e.q_best_nav,
            best_int.c_str(), e.q_best_interaction);
      greedy += e.greedy ? 1 : 0;
      ret += e.reward;
      success = success || e.success;
      if (!e.ok) {
        ++failed;
        const bool same = t > 0 && !steps[t - 1].ok && steps[t - 1].action.type == e.action.type &&
                          steps[t - 1].target_id == e.target_id;
        run = same ? run + 1 : 1;
        if (run > longest) longest = run, longest_end = static_cast<int>(t);
      } else {
        run = 0;
      }
    }
    std::printf(
        "%zu steps, %s, return %.2f; %d greedy; %d failed actions (%.1f%%); longest run of one "
        "repeated failing action: %d",
        steps.size(), success ? "task completed" : "task not completed", ret, greedy, failed,
        steps.empty() ? 0.0 : 100.0 * failed / static_cast<double>(steps.size()), longest);
    if (longest > 0) {
      const agent::ExplainedStep& e = steps[static_cast<std::size_t>(longest_end)];
      std::printf(" (%s on %s, steps %d-%d)", kitchen::action_type_name(e.action.type),
                  e.target_id >= 0 ? kitchen::type_name(e.target_type) : "-",
                  longest_end - longest + 1, longest_end);
    }
    std::printf("\n");
    if (!o->csv.empty()) agent::write_file_atomic(o->csv, csv);
  });
}

}  // namespace cli
