#include "agent/train.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <string>

#include "agent/evaluation.h"
#include "agent/run.h"
#include "agent/run_checkpoint.h"
#include "agent/serialize.h"
#include "agent/slim_checkpoint.h"
#include "arena/alloc_counter.h"
#include "nets/gemm.h"
#include "tests/agent/old_run_headers.h"
#include "tests/agent/tiny_config.h"

namespace {

// A budget small enough for a unit test, with every phase of a run: random steps,
// updates, SIL insertion attempts, two evaluations and checkpoints.
agent::TrainConfig tiny_run(const std::string& agent_slug, const std::string& out) {
  agent::TrainConfig c = agent_test::tiny_train_config(agent_slug, out);
  // COBRA decodes every patch twice per update (~0.6 s at batch 50 even in tiny): fewer
  if (agent_slug == "cobra") c.update_every = 25;
  return c;
}

std::string fresh_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "loadkit_train_" + name;
  std::system(("rm -rf '" + d + "'").c_str());
  return d;
}

// metrics.csv without the wall-clock column (steps_per_sec, the last one).
std::string deterministic_metrics(const std::string& dir) {
  std::ifstream in(dir + "/metrics.csv");
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class TrainPerAgent : public ::testing::TestWithParam<const char*> {};

TEST_P(TrainPerAgent, SameSeedGivesIdenticalMetricsAndWeights) {
  const std::string a = fresh_dir(std::string(GetParam()) + "_a");
  const std::string b = fresh_dir(std::string(GetParam()) + "_b");
  const agent::TrainResult ra = agent::train(tiny_run(GetParam(), a));
  const agent::TrainResult rb = agent::train(tiny_run(GetParam(), b));
  EXPECT_EQ(ra.steps, 120u);
  EXPECT_GT(ra.updates, 0u);
  EXPECT_EQ(ra.weights_hash, rb.weights_hash);
  const std::string ma = deterministic_metrics(a);
  EXPECT_EQ(ma, deterministic_metrics(b));
  EXPECT_EQ(std::count(ma.begin(), ma.end(), '\n'), 3) << ma;  // header + 2 rows
  // another seed learns something else
  agent::TrainConfig c = tiny_run(GetParam(), "");
  c.seed = 4;
  EXPECT_NE(agent::train(c).weights_hash, ra.weights_hash);
}

INSTANTIATE_TEST_SUITE_P(Agents, TrainPerAgent,
                         ::testing::Values("aodqn", "load", "ocn", "cobra", "oracle", "dqn",
                                           "dqn-avg", "load-noattn", "oracle-category"));

// A tiny run of a few hundred steps at 1 and at 2 learner threads: the same final weights
// and the same metrics.csv (every product the split rules allow is split: threshold 0).
TEST(Train, TinyRunIsBitIdenticalAtOneAndTwoThreads) {
  const double saved = nets::min_task_macs();
  nets::set_min_task_macs(0);
  std::uint64_t hashes[2];
  std::string metrics[2];
  for (int threads : {1, 2}) {
    const std::string dir = fresh_dir("threads_" + std::to_string(threads));
    agent::TrainConfig c = tiny_run("load", dir);
    c.steps = 300;
    c.eval_every = 150;
    c.threads = threads;
    const agent::TrainResult r = agent::train(c);
    EXPECT_GT(r.updates, 100u);
    hashes[threads - 1] = r.weights_hash;
    metrics[threads - 1] = deterministic_metrics(dir);
  }
  nets::set_min_task_macs(saved);
  EXPECT_EQ(hashes[0], hashes[1]);
  EXPECT_EQ(metrics[0], metrics[1]);
  EXPECT_EQ(std::count(metrics[0].begin(), metrics[0].end(), '\n'), 3) << metrics[0];
}

// The run uses a learning rate and target smoothing other than the defaults: the resumed
// learner must take them from the checkpoint to end with the same weights.
agent::TrainConfig tuned_run(const std::string& out) {
  agent::TrainConfig c = tiny_run("load", out);
  c.lr = 5e-5f;
  c.target_tau = 0.003f;
  return c;
}

// Runs child() in a forked process, which exits with its value, and returns the wait
// status (-1 if there is no child): a signal the child raises shows as WIFSIGNALED.
int wait_status_of_child(const std::function<int()>& child) {
  const pid_t pid = fork();
  if (pid < 0) {
    ADD_FAILURE() << "fork failed";
    return -1;
  }
  if (pid == 0) _exit(child());
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

// Trains c in a child process that SIGKILLs itself after env step kill_step.
void train_killed_at(agent::TrainConfig c, std::uint64_t kill_step) {
  c.on_step = [kill_step](std::uint64_t step) {
    if (step == kill_step) raise(SIGKILL);
  };
  const int status = wait_status_of_child([&c] {
    agent::train(c);
    return 0;  // not reached
  });
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
}

// --epsilon-from-first-success: epsilon is the schedule's start until a training episode
// first succeeds, then the schedule counted from that episode's end; without it, the
// schedule from step 0. Both runs record the step of their first success.
TEST(Train, EpsilonFromTheFirstSuccessHoldsUntilItAndRunsFromIt) {
  for (const bool anchored : {false, true}) {
    agent::TrainConfig c = tiny_run("oracle", "");
    c.task = "toast-bread";
    c.seed = 5;  // its first training success comes in its first 3,000 steps
    c.steps = 6000;
    c.learn_start = 6000;  // random acting only: the test is about the schedule
    c.epsilon.fraction = 0.5f;
    c.epsilon_from_first_success = anchored;
    agent::Run run;
    agent::build_run(run, c);
    agent::start_episode(run);
    std::uint64_t first = 0;
    int checked_after = 0;
    while (run.st.step < c.steps) {
      const std::uint64_t at = run.st.step;
      const agent::StepReport s = agent::train_step(run);
      const float want = !anchored    ? agent::epsilon_at(c.epsilon, at, c.steps)
                         : first == 0 ? c.epsilon.start
                                      : agent::epsilon_at(c.epsilon, at - first, c.steps);
      ASSERT_EQ(s.epsilon, want) << "step " << at << (anchored ? " anchored" : "");
      if (first != 0) ++checked_after;
      if (s.result.done && s.result.success && first == 0) first = run.st.step;
    }
    ASSERT_GT(first, 0u) << "no training success in the budget: the test cannot see the clock";
    EXPECT_GT(first, 100u) << "a first success this early leaves the hold untested";
    EXPECT_GT(checked_after, 0);
    EXPECT_EQ(run.st.first_success_step, first);
  }
}

// The first-success clock survives a kill and resume: the resumed run is the whole one.
TEST(Train, EpsilonFromTheFirstSuccessResumesBitIdentically) {
  const std::string whole = fresh_dir("anchored_whole"), killed = fresh_dir("anchored_killed");
  const auto anchored = [](const std::string& dir) {
    agent::TrainConfig c = tiny_run("oracle", dir);
    c.task = "toast-bread";
    c.seed = 5;  // its first training success comes before the checkpoint at 3,000
    c.steps = 6000;
    c.eval_every = 3000;
    c.update_every = 16;
    c.epsilon.fraction = 0.5f;
    c.epsilon_from_first_success = true;
    return c;
  };
  const agent::TrainResult r = agent::train(anchored(whole));
  agent::TrainConfig plain = anchored("");
  plain.epsilon_from_first_success = false;
  EXPECT_NE(agent::train(plain).weights_hash, r.weights_hash) << "the setting changed nothing";
  ASSERT_NO_FATAL_FAILURE(train_killed_at(anchored(killed), 4500));
  const agent::CheckpointLearner at_kill =
      agent::read_checkpoint_learner(killed + "/checkpoint.bin");
  ASSERT_GT(at_kill.first_success_step, 0u) << "the checkpoint resumed from holds no first success";
  const agent::TrainResult resumed = agent::resume(killed);
  EXPECT_EQ(resumed.weights_hash, r.weights_hash);
  EXPECT_EQ(deterministic_metrics(killed), deterministic_metrics(whole));
  EXPECT_NE(file_bytes(whole + "/config.txt").find("\nepsilon_from_first_success 1\n"),
            std::string::npos);
}

TEST(Train, ResumeAfterSigkillIsBitIdentical) {
  const std::string whole = fresh_dir("whole"), killed = fresh_dir("killed");
  const agent::TrainResult r = agent::train(tuned_run(whole));
  EXPECT_NE(r.weights_hash, agent::train(tiny_run("load", "")).weights_hash);

  // after the checkpoint at 60, before the one at 120
  ASSERT_NO_FATAL_FAILURE(train_killed_at(tuned_run(killed), 90));

  const agent::TrainResult resumed = agent::resume(killed);
  EXPECT_EQ(resumed.steps, r.steps);
  EXPECT_EQ(resumed.updates, r.updates);
  EXPECT_EQ(resumed.weights_hash, r.weights_hash);
  EXPECT_EQ(deterministic_metrics(killed), deterministic_metrics(whole));
}

// SIGTERM between two rows (install_stop_signals): the run writes its checkpoint at that
// step, not the row's, and returns; resumed, and its slim copy resumed, each ends as the
// uninterrupted run, so a stopped run loses no frame.
TEST(Train, StopSignalCheckpointsBetweenRowsAndResumesBitIdentically) {
  const std::string whole = fresh_dir("stop_whole"), stopped = fresh_dir("stopped"),
                    slim = fresh_dir("stopped_slim");
  const agent::TrainResult r = agent::train(tuned_run(whole));
  const int status = wait_status_of_child([&stopped] {
    agent::install_stop_signals();
    agent::TrainConfig c = tuned_run(stopped);
    c.on_step = [](std::uint64_t step) {
      if (step == 90) raise(SIGTERM);  // between the rows at 60 and 120
    };
    const agent::TrainResult s = agent::train(c);
    return s.stopped_by == SIGTERM && s.steps == 90 ? 0 : 1;
  });
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "not stopped at step 90";
  EXPECT_FALSE(std::filesystem::exists(stopped + "/summary.txt"));

  const agent::SlimResult s = agent::slim_checkpoint(stopped, slim);
  EXPECT_EQ(s.step, 90u);
  for (const std::string& dir : {stopped, slim}) {
    const agent::TrainResult resumed = agent::resume(dir, {}, 0, false);
    EXPECT_EQ(resumed.stopped_by, 0);
    EXPECT_EQ(resumed.steps, r.steps);
    EXPECT_EQ(resumed.updates, r.updates);
    EXPECT_EQ(resumed.weights_hash, r.weights_hash) << dir;
    EXPECT_EQ(deterministic_metrics(dir), deterministic_metrics(whole));
    EXPECT_EQ(file_bytes(dir + "/episodes.bin"), file_bytes(whole + "/episodes.bin"));
  }
}

// A run long enough for its replay buffer to wrap (1024 frames) and for successful episodes
// to reach the SIL buffer (toast-bread, seed 6: two successes before step 2400), so a
// rebuilt experience memory is compared where eviction and SIL copies happen.
agent::TrainConfig slim_run(const std::string& out, std::uint64_t seed = 6) {
  agent::TrainConfig c = tiny_run("load", out);
  c.task = "toast-bread";
  c.seed = seed;
  c.epsilon.fraction = 1.0f;
  c.steps = 3600;
  c.eval_every = 1200;
  c.learn_start = 1000;
  c.update_every = 50;
  return c;
}

// The train_successes column of metrics.csv's row at `step`.
long successes_at(const std::string& dir, std::uint64_t step) {
  std::ifstream in(dir + "/metrics.csv");
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream f(line);
    std::string cell[6];
    for (std::string& x : cell) std::getline(f, x, ',');
    if (cell[0] == std::to_string(step)) return std::stol(cell[5]);
  }
  return -1;
}

// A killed run, copied without its experience memory and resumed, ends as the uninterrupted run:
// the memory rebuilt from episodes.bin is the one the loop filled, to the bit.
TEST(Train, SlimCheckpointResumesBitIdentically) {
  const std::string whole = fresh_dir("slim_whole"), killed = fresh_dir("slim_killed"),
                    slim = fresh_dir("slim_copy");
  const agent::TrainResult r = agent::train(slim_run(whole));
  ASSERT_NO_FATAL_FAILURE(train_killed_at(slim_run(killed), 3000));  // after the checkpoint at 2400
  ASSERT_GT(successes_at(killed, 2400), 0) << "no success before the checkpoint: the SIL "
                                              "buffer is empty, pick another seed";

  const agent::SlimResult s = agent::slim_checkpoint(killed, slim);
  EXPECT_EQ(s.step, 2400u);
  EXPECT_GT(s.episodes, 0u);
  EXPECT_LT(s.slim_bytes * 4, s.full_bytes);  // the memory is most of a checkpoint
  // the copy is cut at the checkpoint: rows to 2400, the records it counts
  EXPECT_EQ(successes_at(slim, 3600), -1);
  EXPECT_LT(file_bytes(slim + "/episodes.bin").size(), file_bytes(killed + "/episodes.bin").size());

  const agent::TrainResult resumed = agent::resume(slim, {}, 0, false);
  EXPECT_EQ(resumed.steps, r.steps);
  EXPECT_EQ(resumed.successes, r.successes);
  EXPECT_EQ(resumed.updates, r.updates);
  EXPECT_EQ(resumed.weights_hash, r.weights_hash);
  EXPECT_EQ(deterministic_metrics(slim), deterministic_metrics(whole));
  EXPECT_EQ(file_bytes(slim + "/episodes.bin"), file_bytes(whole + "/episodes.bin"));
}

// A run resumed without its log (lost, or deleted) logs from its checkpoint on; once the
// buffers' oldest frames are younger than that, slim rebuilds them from the later log,
// and before that it refuses. Seed 1's one success (between steps 2400 and 3600) follows
// the checkpoint at 1200, so at 3600 the SIL buffer is rebuilt from the new log.
TEST(Train, SlimCheckpointRebuildsFromALogThatBeginsAfterStepZero) {
  const std::string whole = fresh_dir("slim_cut_whole"), cut = fresh_dir("slim_cut"),
                    copy = fresh_dir("slim_cut_copy"), big = fresh_dir("slim_cut_big");
  agent::train(slim_run(whole, 1));
  ASSERT_NO_FATAL_FAILURE(train_killed_at(slim_run(cut, 1), 1300));  // after the checkpoint at 1200
  std::remove((cut + "/episodes.bin").c_str());
  // a lost log is refused, unless a new one is asked for
  EXPECT_THROW(agent::resume(cut, {}, 0, false), agent::FormatError);
  agent::resume(cut, {}, 0, false, /*threads=*/1, /*new_episode_log=*/true);
  ASSERT_EQ(successes_at(cut, 3600), 1);
  const agent::SlimResult s = agent::slim_checkpoint(cut, copy);
  EXPECT_EQ(s.step, 3600u);
  // both continue to 4200 alike: the copy's rebuilt buffers are the whole run's
  const agent::TrainResult a = agent::resume(whole, {}, 4200, false);
  const agent::TrainResult b = agent::resume(copy, {}, 4200, false);
  EXPECT_EQ(b.steps, 4200u);
  EXPECT_EQ(a.weights_hash, b.weights_hash);
  EXPECT_EQ(deterministic_metrics(copy), deterministic_metrics(whole));

  // a replay buffer of 4096 frames still holds step 0's frame at 2400: the later log cannot say it
  agent::TrainConfig c = slim_run(big, 1);
  c.replay_frames = 4096;
  c.steps = 2400;
  ASSERT_NO_FATAL_FAILURE(train_killed_at(c, 1300));
  std::remove((big + "/episodes.bin").c_str());
  agent::resume(big, {}, 0, false, /*threads=*/1, /*new_episode_log=*/true);
  try {
    agent::slim_checkpoint(big, fresh_dir("slim_cut_big_copy"));
    ADD_FAILURE() << "slim accepted a log that begins after the replay buffer's oldest frame";
  } catch (const agent::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("begins after the oldest frame of the replay buffer"),
              std::string::npos)
        << e.what();
  }
}

// A log that is not the run's own is refused in one line, by slim before it writes, and
// by resume before it trains.
TEST(Train, SlimCheckpointRefusesALogThatDoesNotRebuildItsMemory) {
  const std::string a = fresh_dir("slim_a"), b = fresh_dir("slim_b"), copy = fresh_dir("slim_c");
  // two finished training episodes each: their records are what the rebuild replays
  agent::TrainConfig c = slim_run(a);
  c.steps = 1200;
  agent::train(c);
  c.out = b;
  c.seed = 1;
  agent::train(c);
  auto expect_refused = [](const std::function<void()>& f, const char* what) {
    try {
      f();
      ADD_FAILURE() << what << ": accepted";
    } catch (const agent::FormatError& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("episodes.bin"), std::string::npos) << e.what();
    }
  };
  const std::string log_a = file_bytes(a + "/episodes.bin");
  auto put_log = [](const std::string& dir, const std::string& bytes) {
    std::ofstream(dir + "/episodes.bin", std::ios::binary | std::ios::trunc) << bytes;
  };
  put_log(a, file_bytes(b + "/episodes.bin"));  // another seed's episodes
  expect_refused([&] { agent::slim_checkpoint(a, copy); }, "another run's log");
  put_log(a, log_a.substr(0, log_a.size() / 2));  // records missing
  expect_refused([&] { agent::slim_checkpoint(a, copy); }, "a cut log");
  put_log(a, log_a);
  agent::slim_checkpoint(a, copy);
  put_log(copy, file_bytes(b + "/episodes.bin"));
  expect_refused([&] { agent::resume(copy, {}, 0, false); }, "resume with another run's log");
  // with its own log, slimmed in place, it resumes as its full copy does
  const std::string full = fresh_dir("slim_full");
  std::filesystem::copy(a, full);
  const agent::SlimResult in_place = agent::slim_checkpoint(a, a);
  EXPECT_EQ(in_place.step, 1200u);
  EXPECT_LT(std::filesystem::file_size(a + "/checkpoint.bin") * 4, in_place.full_bytes);
  EXPECT_EQ(agent::resume(a, {}, 1500, false).weights_hash,
            agent::resume(full, {}, 1500, false).weights_hash);
}

TEST(Train, TrainingStepsDoNotAllocateAfterWarmUp) {
  // count across the steps between two evaluations (they write files; steps must not)
  agent::TrainConfig c = tiny_run("load", "");
  std::uint64_t at_start = 0, at_end = 0;
  c.on_step = [&](std::uint64_t step) {
    if (step == 70) at_start = arena::counted_allocations();
    if (step == 115) at_end = arena::counted_allocations();
  };
  arena::AllocGuard guard;
  agent::train(c);
  EXPECT_GT(guard.allocations(), 0u);  // the guard counts (start-up allocates)
  EXPECT_EQ(at_end - at_start, 0u);
}

// `loadkit bench train` says whether the SIL buffer and the return bound took part: the
// warm-up is the epsilon-annealed policy, and seed 7's 3000 steps of toast-bread succeed.
TEST(Train, BenchReportsItsSilDrawsAndBoundLifts) {
  agent::TrainConfig c = tiny_run("load", "");
  c.task = "toast-bread";
  c.seed = 7;
  c.epsilon.fraction = 1.0f;
  c.learn_start = 3000;
  c.update_every = 4;
  c.replay_frames = 4096;
  c.sil_frames = 2048;
  const agent::TrainBench off = agent::bench_train(c, 40);
  c.sil_return_bound = true;
  const agent::TrainBench on = agent::bench_train(c, 40);
  ASSERT_GT(off.sil_frames, 0u) << "seed 7's warm-up no longer succeeds: pick another seed";
  EXPECT_EQ(on.sil_frames, off.sil_frames);  // the warm-up has no updates: same episodes
  EXPECT_EQ(off.updates, 10u);
  EXPECT_GT(off.from_sil, 0.0);
  // The same SIL draws: no timed episode succeeds, so both runs sample one SIL buffer.
  EXPECT_EQ(on.from_sil, off.from_sil);
  EXPECT_EQ(off.bound_lifts, 0.0);
  EXPECT_GT(on.bound_lifts, 0.0);
  EXPECT_EQ(on.allocs_per_update, 0.0);
}

// --td-bound reaches the learner as the kitchen's return bounds, [-4, 0.96], and clamps: with
// every value started at +10 (q_init) every bootstrapped target is above them. Off, none is
// clamped. config.txt says so only when it is on.
TEST(Train, TdTargetBoundIsTheRunsOwnAndClamps) {
  agent::TrainConfig c = tiny_run("oracle", "");
  c.learn_start = 200;
  c.q_init = 10.0f;
  const agent::TrainBench off = agent::bench_train(c, 40);
  c.td_target_bound = true;
  const agent::TrainBench on = agent::bench_train(c, 40);
  EXPECT_EQ(off.target_clamps, 0.0);
  EXPECT_GT(on.target_clamps, 0.0);
  EXPECT_EQ(on.allocs_per_update, 0.0);
  // values near 10: off, their targets are near 10 too; on, they are 0.96, (10 - 0.96)^2 away
  EXPECT_LT(off.td_loss, 1.0);
  EXPECT_GT(on.td_loss, 50.0);
  const std::unique_ptr<agent::Learner> L = agent::make_learner(c);
  EXPECT_FLOAT_EQ(L->cfg.target_max, 0.96f);
  EXPECT_NEAR(L->cfg.target_min, -4.0f, 1e-5f);
  c.td_target_bound = false;
  EXPECT_TRUE(std::isinf(agent::make_learner(c)->cfg.target_max));
}

TEST(Train, BadConfigurationIsRefusedInOneLine) {
  agent::TrainConfig c = tiny_run("load", "");
  c.task = "boil-egg";
  EXPECT_THROW(agent::validate(c), std::invalid_argument);
  c = tiny_run("lood", "");
  EXPECT_THROW(agent::validate(c), std::invalid_argument);
  c = tiny_run("load", "");
  c.preset = "huge";
  EXPECT_THROW(agent::validate(c), std::invalid_argument);
  c = tiny_run("load", "");
  c.lr = 0.0f;
  EXPECT_THROW(agent::validate(c), std::invalid_argument);
  c = tiny_run("load", "");
  c.target_tau = 1.5f;
  EXPECT_THROW(agent::validate(c), std::invalid_argument);
}

// --lr and --target-tau reach the learner (the weights differ from the paper values') and
// are listed in config.txt; the SIGKILL test below shows the checkpoint keeps them.
// Each setting reaches the learner (the weights differ) and config.txt. The runs are
// shortened to 60 steps (one evaluation, 20 updates): the test runs six of them.
TEST(Train, LearningSettingsAreTheRunsOwn) {
  auto short_run = [](const char* slug) {
    agent::TrainConfig c = tiny_run(slug, "");
    c.steps = c.eval_every = 60;
    return c;
  };
  const agent::TrainResult paper = agent::train(short_run("aodqn"));
  agent::TrainConfig c = short_run("aodqn");
  c.lr = 1e-4f;
  EXPECT_NE(agent::train(c).weights_hash, paper.weights_hash);
  c = short_run("aodqn");
  c.target_tau = 0.005f;
  const agent::TrainResult tau = agent::train(c);
  EXPECT_NE(tau.weights_hash, paper.weights_hash);
  c.q_init = -2.5f;
  const std::string dir = fresh_dir("tau_config");
  c.out = dir;
  EXPECT_NE(agent::train(c).weights_hash, tau.weights_hash);
  std::ifstream cfg(dir + "/config.txt");
  const std::string text((std::istreambuf_iterator<char>(cfg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\ntarget_tau 0.005\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nlr 1.8e-05\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nq_init -2.5\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nmodel_temperature 8.75e-05\n"), std::string::npos) << text;
  c.q_init = std::nanf("");
  EXPECT_THROW(agent::train(c), std::invalid_argument);
  // the LOAD head's temperature reaches the head
  const agent::TrainResult load = agent::train(short_run("load"));
  c = short_run("load");
  c.model_temperature = 0.05f;
  EXPECT_NE(agent::train(c).weights_hash, load.weights_hash);
  c.model_temperature = 0.0f;
  EXPECT_THROW(agent::train(c), std::invalid_argument);
}

// The SIL return bound is a run setting like the others (config.txt, checkpoint header),
// and a version-6 checkpoint (written before the setting existed, so without its byte)
// still reads, as a run without the bound.
TEST(Train, SilBoundIsTheRunsOwnAndVersion6HeadersStillRead) {
  const std::string dir = fresh_dir("sil_bound");
  agent::TrainConfig c = tiny_run("aodqn", dir);
  c.steps = c.eval_every = 60;
  c.sil_return_bound = true;
  agent::train(c);
  std::ifstream cfg(dir + "/config.txt");
  const std::string text((std::istreambuf_iterator<char>(cfg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\nsil_return_bound 1\n"), std::string::npos) << text;
  {
    agent::Reader r(dir + "/checkpoint.bin");
    EXPECT_TRUE(agent::read_run_header(r).sil_return_bound);
  }
  // the version-6 header: the same fields without sil_return_bound
  const std::string old = dir + "/v6.bin";
  agent_test::write_old_run_header(old, c, 6);
  agent::Reader r(old);
  const agent::TrainConfig back = agent::read_run_header(r);
  EXPECT_FALSE(back.sil_return_bound);
  EXPECT_EQ(back.sil_frames, c.sil_frames);
  EXPECT_EQ(back.patch, c.patch);
}

// Training into a directory that holds a run is refused before anything is written: the
// run's rows and log stay as they were, and it still resumes.
TEST(Train, NewRunIntoARunsDirectoryIsRefused) {
  const std::string d = fresh_dir("occupied");
  agent::TrainConfig c = tiny_run("aodqn", d);
  c.steps = c.eval_every = 60;
  agent::train(c);
  const std::string rows = file_bytes(d + "/metrics.csv"), log = file_bytes(d + "/episodes.bin");
  try {
    agent::train(c);
    ADD_FAILURE() << "a second run into " << d << " was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("already holds a run"), std::string::npos) << e.what();
  }
  EXPECT_EQ(file_bytes(d + "/metrics.csv"), rows);
  EXPECT_EQ(file_bytes(d + "/episodes.bin"), log);
  EXPECT_EQ(agent::resume(d, {}, 120, false).steps, 120u);
}

TEST(Train, MalformedCheckpointIsRefused) {
  const std::string d = fresh_dir("malformed");
  std::system(("mkdir -p '" + d + "'").c_str());
  { std::ofstream(d + "/checkpoint.bin") << "not a checkpoint at all"; }
  EXPECT_THROW(agent::resume(d), std::runtime_error);
  EXPECT_THROW(agent::evaluate_checkpoint(d + "/checkpoint.bin", 1, 1, 0.1f), std::runtime_error);
  EXPECT_THROW(agent::evaluate_checkpoint(d + "/missing.bin", 1, 1, 0.1f), std::runtime_error);
}

TEST(Train, EvaluatesACheckpoint) {
  const std::string d = fresh_dir("eval");
  agent::train(tiny_run("oracle", d));
  const agent::EvalResult e = agent::evaluate_checkpoint(d + "/checkpoint.bin", 1, 5, 0.1f);
  EXPECT_EQ(e.episodes, 1u);
  EXPECT_GT(e.frames, 0u);
}

}  // namespace
