// Building a training run and its one step (see run.h).
#include "agent/run.h"

#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "agent/serialize.h"
#include "arena/alloc_counter.h"
#include "engine/hash.h"
#include "kitchen/model.h"

namespace agent {

std::unique_ptr<Learner> make_learner(const TrainConfig& c) {
  AgentSpec spec;
  parse_agent(c.agent, &spec);
  nets::ModelConfig net = net_config(c.preset);
  net.patch = c.patch;
  LearnerConfig lc = learner_config_for(net);
  lc.adam.lr = c.lr;
  lc.tau = c.target_tau;
  lc.q_init = c.q_init;
  lc.model.temperature = c.model_temperature;
  lc.sil_return_bound = c.sil_return_bound;
  if (c.td_target_bound) {
    const kitchen::KitchenConfig kc = kitchen_config_of(c);
    set_td_target_bounds(lc, kc.step_penalty, kc.success_reward);
  }
  return std::make_unique<Learner>(net, spec, lc, c.seed);
}

void use_threads(Run& run, int threads) {
  set_pool(*run.learner, nullptr);
  run.pool.reset();
  if (threads > 1) run.pool = std::make_unique<nets::ThreadPool>(threads);
  set_pool(*run.learner, run.pool.get());
  run.cfg.threads = threads;
}

void build_run(Run& run, const TrainConfig& config) {
  TrainConfig c = config;
  if (c.update_every == 0) c.update_every = default_update_every(c.preset);
  validate(c);
  run.cfg = c;
  parse_agent(c.agent, &run.spec);
  kitchen::parse_task(c.task, &run.task);
  run.learner = make_learner(c);
  use_threads(run, c.threads);
  env_init(run.env, run.task, c.patch, kitchen_config_of(c));
  env_init(run.eval_env, run.task, c.patch, kitchen_config_of(c));
  const MemoryLayout layout = env_layout(run.env, uses_pixels(run.spec), !uses_pixels(run.spec));
  check_observation_contract(run.learner->online.cfg, layout);
  memory_init(run.main, layout, c.replay_frames,
              static_cast<std::uint64_t>(c.replay_frames) * kObjectsPerFrameBudget,
              "replay buffer");
  memory_init(run.sil, layout, c.sil_frames,
              static_cast<std::uint64_t>(c.sil_frames) * kObjectsPerFrameBudget, "SIL buffer");
  run.st = TrainState{};
  run.st.episode_seeds = c.seed ^ 0x657069736f646573ull;  // "episodes"
  run.st.explore = engine::Rng::from_seed(c.seed, 0x6578706c6f7265ull /* "explore" */);
}

void start_episode(Run& run) {
  const std::uint64_t seed = engine::splitmix64(run.st.episode_seeds);
  env_reset(run.env, seed);
  if (run.episodes) episode_log_begin(*run.episodes, seed);  // episode log hook
  run.st.episode_start = memory_begin(run.main, env_frame(run.env));
  run.st.episode_return = 0.0;
}

StepReport train_step(Run& run) {
  const TrainConfig& c = run.cfg;
  TrainState& st = run.st;
  StepReport out;
  // act, step, store
  out.epsilon = epsilon_since(c.epsilon, st.step, c.steps, c.epsilon_from_first_success,
                              st.first_success_step);
  const int a = act(*run.learner, env_frame(run.env), out.epsilon, st.explore);
  const kitchen::Action action = decode_action(a);
  if (run.episodes) episode_log_action(*run.episodes, action);  // episode log hook
  const kitchen::StepResult r = env_step(run.env, action);
  out.result = r;
  memory_step(run.main, action.type, action.target, r.reward, r.success, env_frame(run.env));
  st.episode_return += r.reward;
  ++st.step;
  if (r.done) {
    // episode log hook: one appended record per finished episode
    if (run.episodes)
      episode_log_end(*run.episodes, kitchen::hash(*run.env.data), EpisodeKind::Training, st.step);
    ++st.episodes;
    if (r.success) {
      if (st.successes++ == 0) st.first_success_step = st.step;
      memory_copy_episode(run.main, st.episode_start, run.sil);
    }
    start_episode(run);
  }
  // learn
  if (st.step >= c.learn_start && st.step % static_cast<std::uint64_t>(c.update_every) == 0) {
    const std::uint64_t a0 = arena::counted_allocations();
    const double t0 = now_seconds();
    out.update = update(*run.learner, run.main, run.sil);
    out.update_seconds = now_seconds() - t0;
    out.update_allocs = arena::counted_allocations() - a0;
    out.updated = true;
    st.loss_sum += out.update.td_loss;
    st.aux_sum += out.update.aux_loss;
    ++st.loss_n;
  }
  return out;
}

// Episode log (agent/episode_log.h): seed, actions and final Data hash of every training
// and evaluation episode in OUT/episodes.bin, so `loadkit replay OUT --episode K` replays it.
EpisodeLogHeader episode_log_header(const Run& run) {
  EpisodeLogHeader h;
  h.kitchen = kitchen::trace_header(run.task, run.env.model->cfg, 0);
  h.kitchen.patch_size = run.cfg.patch;
  h.kitchen.policy = kitchen::TracePolicy::Agent;
  std::snprintf(h.kitchen.producer, sizeof h.kitchen.producer, "loadkit train");
  std::snprintf(h.agent, sizeof h.agent, "%s", run.cfg.agent.c_str());
  std::snprintf(h.preset, sizeof h.preset, "%s", run.cfg.preset.c_str());
  return h;
}

void open_episode_log(Run& run, LogOpen how, std::uint32_t keep) {
  run.episodes = std::make_unique<EpisodeLog>();
  const std::string path = join(run.cfg.out, "episodes.bin");
  if (how == LogOpen::Resume) {
    const std::string note = episode_log_resume(*run.episodes, path, episode_log_header(run), keep);
    if (!note.empty()) std::fprintf(stderr, "loadkit: %s\n", note.c_str());
    return;
  }
  std::error_code ec;
  if (how == LogOpen::Restart && std::filesystem::exists(path, ec))
    throw FormatError(path + " exists: a new episode log starts only where the old one is gone");
  episode_log_create(*run.episodes, path, episode_log_header(run));
}

std::string join(const std::string& dir, const char* name) {
  return dir + "/" + name;
}

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void make_dir(const std::string& dir) {
  std::string p;
  for (std::size_t i = 0; i <= dir.size(); ++i) {
    if (i == dir.size() || dir[i] == '/') {
      if (!p.empty()) mkdir(p.c_str(), 0755);
    }
    if (i < dir.size()) p += dir[i];
  }
  struct stat sb;
  if (stat(dir.c_str(), &sb) != 0 || !S_ISDIR(sb.st_mode))
    throw FormatError("cannot create run directory " + dir);
}

}  // namespace agent
