// cli/commands.h: the training-run options shared by `loadkit train`, `loadkit bench train`
// and `loadkit sweep plan` (all configure one agent::TrainConfig).
#include <stdexcept>

#include "agent/protocol.h"
#include "agent/train_config.h"
#include "cli/commands.h"
#include "cli/number_flags.h"
#include "nets/thread_pool.h"

namespace cli {

void add_train_config_options(CLI::App* cmd, agent::TrainConfig& c) {
  cmd->add_option("--task", c.task, "Task slug (e.g. fill-cup, toast-bread)");
  cmd->add_option("--agent", c.agent,
                  "aodqn|load|ocn|cobra|oracle|dqn|dqn-avg|load-noattn|oracle-category");
  cmd->add_option("--seed", c.seed, "Run seed");
  cmd->add_option("--protocol", c.protocol,
                  "Learning protocol, the base the flags below override: paper (the defaults), "
                  "results (docs/results.md: --update-every 4 --lr 1e-4 --target-tau 0.005 "
                  "--sil-bound, and --model-temperature 0.05 for load) or matrix (results "
                  "with --td-bound --epsilon-from-first-success)");
  cmd->add_option("--preset", c.preset, "Network preset: compact|paper|tiny");
  cmd->add_option("--update-every", c.update_every,
                  "Env steps per gradient step (default: 8 for compact, 4 for paper/tiny)")
      ->check(integer(1, kMaxCount));
  cmd->add_option("--epsilon-fraction", c.epsilon.fraction,
                  "Fraction of the steps over which epsilon goes 1 -> 0.1")
      ->check(real(0, 1));
  cmd->add_flag("--epsilon-from-first-success,!--no-epsilon-from-first-success",
                c.epsilon_from_first_success,
                "Epsilon stays at 1 until a training episode first succeeds, and its schedule "
                "runs from there (off: from step 0, the paper's); --no-epsilon-from-first-success "
                "turns it off");
  cmd->add_option("--lr", c.lr, "Adam learning rate (paper: 1.8e-5)")
      ->check(real(0, 1, Open::Both));
  cmd->add_option("--target-tau", c.target_tau,
                  "Polyak target smoothing per gradient step (paper: 0.00067)")
      ->check(real(0, 1, Open::Low));
  cmd->add_option("--model-temperature", c.model_temperature,
                  "Temperature of the LOAD object model's logits (paper: 8.75e-5)")
      ->check(real(0, 100, Open::Low));
  cmd->add_option("--q-init", c.q_init,
                  "Added to the Q heads' output biases at init (0: standard; -4: the value of "
                  "never finishing)")
      ->check(real(-1000, 1000));
  cmd->add_flag("--sil-bound,!--no-sil-bound", c.sil_return_bound,
                "SIL samples' TD targets bounded below by their return to success (Oh et al. "
                "2018; off: the paper's text); --no-sil-bound turns it off");
  cmd->add_flag("--td-bound,!--no-td-bound", c.td_target_bound,
                "Every TD target clamped to the returns the rewards allow, [-4, 0.96] "
                "(off: the paper's); --no-td-bound turns it off");
  cmd->add_option("--replay", c.replay_frames,
                  "Replay buffer frames, the experience memory (paper: 150000)")
      ->check(integer(1024, kMaxBufferFrames));
  cmd->add_option("--sil", c.sil_frames, "SIL buffer frames (paper: 50000)")
      ->check(integer(1024, kMaxBufferFrames));
  cmd->add_option("--patch", c.patch, "Object patch side: 32 or 64")->check(one_of({32, 64}));
  cmd->add_option("--visibility", c.visibility,
                  "How objects are listed: pixel-box (a pixel bounding box of more than 50 px, "
                  "the paper's environment table) or rendered (more than 50 rendered pixels)")
      ->capture_default_str();
  add_layout_option(cmd, &c.layout);
  c.threads = nets::default_threads();
  cmd->add_option(
         "--threads", c.threads,
         "Learner threads (default: the cores this process may use; the results are the same)")
      ->check(integer(1, nets::kMaxThreads));
}

void apply_train_protocol(CLI::App* cmd, agent::TrainConfig& c) {
  auto given = [cmd](const char* flag) { return cmd->get_option(flag)->count() > 0; };
  agent::ProtocolOverrides keep;
  keep.update_every = given("--update-every");
  keep.lr = given("--lr");
  keep.target_tau = given("--target-tau");
  keep.model_temperature = given("--model-temperature");
  keep.sil_return_bound = given("--sil-bound");
  keep.td_target_bound = given("--td-bound");
  keep.epsilon_from_first_success = given("--epsilon-from-first-success");
  try {
    agent::apply_protocol(c, c.protocol, keep);
  } catch (const std::invalid_argument& e) {
    throw Error(e.what());
  }
}

void add_train_budget_options(CLI::App* cmd, agent::TrainConfig& c) {
  cmd->add_option("--steps", c.steps, "Environment steps (paper: 500000)")
      ->check(integer(1, kMaxCount));
  cmd->add_option("--eval-every", c.eval_every, "Evaluate every N steps (paper: 25000)")
      ->check(integer(1, kMaxCount));
  cmd->add_option("--eval-frames", c.eval_frames, "Frames per evaluation (paper: 5000)")
      ->check(integer(1, kMaxCount));
  cmd->add_option("--learn-start", c.learn_start, "Env steps before the first update")
      ->check(integer(0, kMaxCount));
}

}  // namespace cli
