// The training loop, its stop signals and its bench (see train.h).
#include "agent/train.h"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "agent/duration_text.h"
#include "agent/evaluation.h"
#include "agent/metrics.h"
#include "agent/run.h"
#include "agent/run_checkpoint.h"
#include "agent/run_summary.h"
#include "agent/run_text.h"
#include "agent/serialize.h"
#include "arena/alloc_counter.h"
#include "engine/fingerprint.h"
#include "engine/hash.h"
#include "kitchen/model.h"
#include "kitchen/trace.h"

namespace agent {

namespace {

// The signal that asked the loop to stop (install_stop_signals), 0 while none has.
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void request_stop(int sig) {
  g_stop_signal = sig;
}

void print_progress(const Run& run, bool tty, double sps) {
  const std::uint64_t total = run.cfg.steps, step = run.st.step;
  const double frac = total > 0 ? static_cast<double>(step) / total : 1.0;
  const double eta = sps > 0 ? static_cast<double>(total - step) / sps : 0.0;
  if (tty) {
    char bar[31];
    const int filled = static_cast<int>(frac * 30);
    for (int i = 0; i < 30; ++i) bar[i] = i < filled ? '#' : '.';
    bar[30] = 0;
    std::fprintf(stderr, "\r[%s] %3.0f%% %llu/%llu  %.0f steps/s  eta %s  eval success %.2f  ", bar,
                 frac * 100, static_cast<unsigned long long>(step),
                 static_cast<unsigned long long>(total), sps, duration_text(eta).c_str(),
                 run.st.last_eval_success);
  } else {
    std::fprintf(stderr, "step %llu/%llu (%.0f%%)  %.0f steps/s  eta %s  eval success %.3f\n",
                 static_cast<unsigned long long>(step), static_cast<unsigned long long>(total),
                 frac * 100, sps, duration_text(eta).c_str(), run.st.last_eval_success);
  }
  std::fflush(stderr);
}

// saved_step: the step of the run's checkpoint on disk (kNoCheckpoint for a new run), so
// a stop writes one only when the state has moved past it.
inline constexpr std::uint64_t kNoCheckpoint = ~0ull;
TrainResult loop(Run& run, std::uint64_t saved_step) {
  const TrainConfig& c = run.cfg;
  Learner& L = *run.learner;
  TrainState& st = run.st;
  const bool tty = c.progress && isatty(2) != 0;
  double seg_start = now_seconds(), seg_steps = 0, last_print = seg_start;
  double sps = 0.0;
  while (st.step < c.steps) {
    if (g_stop_signal != 0) break;  // at a step boundary: the state is one a checkpoint holds
    const StepReport taken = train_step(run);
    seg_steps += 1;
    if (c.on_step) c.on_step(st.step);
    if (c.progress && tty && (st.step & 63) == 0) {
      const double t = now_seconds();
      if (t - last_print > 0.5) {
        sps = seg_steps / (t - seg_start);
        print_progress(run, true, sps);
        last_print = t;
      }
    }
    // evaluate, record, checkpoint
    if (st.step % c.eval_every == 0 || st.step == c.steps) {
      const double t = now_seconds();
      st.seconds += t - seg_start;
      sps = seg_steps / std::max(1e-9, t - seg_start);
      const std::uint64_t eval_seed = engine::hash_combine(c.seed, st.evals + 1);
      const EvalResult e = run_eval(L, run.eval_env, c.eval_frames, 0, eval_seed, c.eval_epsilon,
                                    run.episodes.get(), st.step);
      MetricsRow row;
      row.step = st.step;
      row.eval_success = e.success_rate;
      row.eval_return = e.mean_return;
      row.eval_episodes = e.episodes;
      row.train_episodes = st.episodes;
      row.train_successes = st.successes;
      row.updates = L.updates;
      row.epsilon = taken.epsilon;
      row.td_loss = st.loss_n > 0 ? st.loss_sum / st.loss_n : 0.0;
      row.aux_loss = st.loss_n > 0 ? st.aux_sum / st.loss_n : 0.0;
      row.steps_per_sec = sps;
      st.loss_sum = st.aux_sum = 0.0;
      st.loss_n = 0;
      ++st.evals;
      st.last_eval_success = e.success_rate;
      if (e.success_rate > st.max_eval_success) st.max_eval_success = e.success_rate;
      if (!c.out.empty()) append_metrics_row(join(c.out, "metrics.csv"), row);
      checkpoint_at_current_step(run);
      saved_step = st.step;
      if (c.progress) {
        if (tty) std::fputc('\n', stderr);
        print_progress(run, false, sps);
      }
      seg_start = now_seconds();
      seg_steps = 0;
    }
  }
  TrainResult res;
  if (st.step < c.steps) {  // stopped by a signal: checkpoint here, no summary
    st.seconds += now_seconds() - seg_start;
    if (st.step != saved_step) checkpoint_at_current_step(run);
    res.stopped_by = g_stop_signal;
  }
  res.steps = st.step;
  res.episodes = st.episodes;
  res.successes = st.successes;
  res.updates = L.updates;
  res.max_eval_success = st.max_eval_success;
  res.last_eval_success = st.last_eval_success;
  res.weights_hash = weights_hash(L);
  res.seconds = st.seconds;
  if (!c.out.empty() && res.stopped_by == 0) {
    RunSummary s;
    s.task = c.task;
    s.agent = c.agent;
    s.preset = c.preset;
    s.seed = c.seed;
    s.steps = st.step;
    s.episodes = st.episodes;
    s.max_eval_success = st.max_eval_success;
    s.final_eval_success = st.last_eval_success;
    s.updates = L.updates;
    s.train_seconds = st.seconds;
    s.weights = res.weights_hash;
    write_file_atomic(join(c.out, "summary.txt"), summary_text(s));
  }
  return res;
}

}  // namespace

void install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = request_stop;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;  // a second signal takes its default action: the process ends
  for (const int sig : {SIGINT, SIGTERM}) {
    struct sigaction old {};
    sigaction(sig, nullptr, &old);
    // a signal the parent set to be ignored stays ignored (a shell's background job ignores
    // SIGINT, so a Ctrl-C meant for the foreground does not stop it)
    if (old.sa_handler != SIG_IGN) sigaction(sig, &sa, nullptr);
  }
}

TrainResult train(const TrainConfig& c) {
  // a new run would truncate the directory's metrics and episode log: refuse, do not lose them
  struct stat sb;
  if (!c.out.empty() && stat(join(c.out, "checkpoint.bin").c_str(), &sb) == 0)
    throw std::invalid_argument(c.out +
                                " already holds a run (checkpoint.bin): continue it with "
                                "--resume " +
                                c.out + ", or delete it or choose another --out");
  Run run;
  build_run(run, c);
  if (!c.out.empty()) {
    make_dir(c.out);
    write_file_atomic(join(c.out, "config.txt"), config_text(run.cfg));  // defaults resolved
    write_file_atomic(join(c.out, "metrics.csv"), metrics_header());
    open_episode_log(run, LogOpen::Fresh, 0);
  }
  start_episode(run);
  return loop(run, kNoCheckpoint);
}

TrainResult resume(const std::string& run_dir, const std::function<void(std::uint64_t)>& on_step,
                   std::uint64_t steps, bool progress, int threads, bool new_episode_log) {
  Run run;
  LoadedRun loaded;
  load_run(run, run_dir, progress, loaded);
  use_threads(run, threads);
  run.cfg.on_step = on_step;
  // the log first: a missing or damaged one refuses the resume before any file changes. It
  // keeps the records written before the checkpoint (later ones are played again) and
  // continues the training episode that was open then, so the log has no gap and no repeat
  open_episode_log(run, new_episode_log ? LogOpen::Restart : LogOpen::Resume,
                   static_cast<std::uint32_t>(run.st.logged_episodes));
  if (new_episode_log) run.st.logged_episodes = 0;
  run.episodes->episode[static_cast<int>(EpisodeKind::Training)] = loaded.open;
  // the run's text files are checked whole too before the run appends to them
  read_config_text(join(run_dir, "config.txt"));
  truncate_metrics(join(run_dir, "metrics.csv"), run.st.step);
  if (steps != 0) {
    if (steps < run.st.step)
      throw std::invalid_argument("--steps " + std::to_string(steps) + " is below the " +
                                  std::to_string(run.st.step) + " steps already taken");
    run.cfg.steps = steps;  // a longer budget: the epsilon schedule stretches with it
    write_file_atomic(join(run_dir, "config.txt"), config_text(run.cfg));
  }
  env_observe(run.env);
  return loop(run, run.st.step);
}

TrainBench bench_train(const TrainConfig& cfg, std::uint64_t timed_steps) {
  TrainConfig c = cfg;
  if (c.update_every == 0) c.update_every = default_update_every(c.preset);
  c.out.clear();
  c.progress = false;
  c.steps = c.learn_start + timed_steps + 1;
  c.eval_every = c.steps + 1;
  Run run;
  build_run(run, c);
  start_episode(run);
  const TrainState& st = run.st;
  TrainBench b;
  double update_seconds = 0.0;
  std::uint64_t update_allocs = 0;
  auto one_step = [&](bool timed) {
    const StepReport s = train_step(run);
    if (timed && s.updated) {
      const UpdateStats& u = s.update;
      b.aux_loss += u.aux_loss;
      b.aux_capped += u.aux_capped;
      b.td_loss += u.td_loss;
      b.grad_norm += u.grad_norm;
      b.from_sil += u.from_sil;
      b.bound_lifts += u.bound_lifts;
      b.target_clamps += u.target_clamps;
      update_seconds += s.update_seconds;
      update_allocs += s.update_allocs;
      ++b.updates;
    }
  };
  while (st.step < c.learn_start + static_cast<std::uint64_t>(c.update_every)) one_step(false);
  b.sil_frames = live_frames(run.sil);
  arena::AllocGuard guard;
  const double t0 = now_seconds();
  for (std::uint64_t i = 0; i < timed_steps; ++i) one_step(true);
  const double dt = now_seconds() - t0;
  b.steps = timed_steps;
  b.update_every = c.update_every;
  b.env_steps_per_sec = timed_steps / std::max(1e-9, dt);
  b.ms_per_update = b.updates > 0 ? 1000.0 * update_seconds / b.updates : 0.0;
  b.allocs_per_update = b.updates > 0 ? static_cast<double>(update_allocs) / b.updates : 0.0;
  if (b.updates > 0) {
    b.aux_loss /= static_cast<double>(b.updates);
    b.aux_capped /= static_cast<double>(b.updates);
    b.td_loss /= static_cast<double>(b.updates);
    b.grad_norm /= static_cast<double>(b.updates);
    b.from_sil /= static_cast<double>(b.updates);
    b.bound_lifts /= static_cast<double>(b.updates);
    b.target_clamps /= static_cast<double>(b.updates);
  }
  b.allocs_per_step =
      static_cast<double>(guard.allocations()) / std::max<std::uint64_t>(1, timed_steps);
  return b;
}

}  // namespace agent
