// Evaluation episodes (see evaluation.h).
#include "agent/evaluation.h"

#include <memory>
#include <stdexcept>

#include "agent/policy.h"
#include "engine/hash.h"
#include "engine/rng.h"
#include "kitchen/model.h"

namespace agent {

EvalResult run_eval(Learner& L, Env& env, std::uint64_t frames, std::uint64_t episodes_max,
                    std::uint64_t seed, float epsilon, EpisodeLog* log, std::uint64_t step,
                    ExploreStats* stages) {
  constexpr EpisodeKind kEval = EpisodeKind::Evaluation;
  EvalResult r;
  engine::Rng rng = engine::Rng::from_seed(seed, 0x6576616cull);
  std::uint64_t seeds = seed;
  auto reset = [&] {
    const std::uint64_t s = engine::splitmix64(seeds);
    env_reset(env, s);
    if (log != nullptr) episode_log_begin(*log, s, kEval);
  };
  reset();
  double ret = 0.0, ret_sum = 0.0;
  while ((frames == 0 || r.frames < frames) && (episodes_max == 0 || r.episodes < episodes_max)) {
    const kitchen::Action a = decode_action(act(L, env_frame(env), epsilon, rng));
    if (log != nullptr) episode_log_action(*log, a, kEval);
    const int target = stages != nullptr ? explore_target(*env.data, a) : -1;
    if (stages != nullptr) explore_frame(*stages, *env.model, *env.data);
    const kitchen::StepResult s = env_step(env, a);
    if (stages != nullptr) explore_action(*stages, *env.model, *env.data, a, target, s);
    ++r.frames;
    ret += s.reward;
    if (s.done) {
      if (log != nullptr) episode_log_end(*log, kitchen::hash(*env.data), kEval, step);
      ++r.episodes;
      r.successes += s.success ? 1 : 0;
      if (stages != nullptr) explore_episode_end(*stages, s.success);
      ret_sum += ret;
      ret = 0.0;
      reset();
    }
  }
  r.success_rate = r.episodes > 0 ? static_cast<double>(r.successes) / r.episodes : 0.0;
  r.mean_return = r.episodes > 0 ? ret_sum / r.episodes : 0.0;
  return r;
}

EvalResult evaluate_checkpoint(const std::string& checkpoint, std::uint64_t episodes,
                               std::uint64_t seed, float epsilon, int threads,
                               ExploreStats* stages) {
  if (episodes < 1 || episodes > 1000000)
    throw std::invalid_argument("episodes must be in [1, 1000000]");
  if (!(epsilon >= 0.0f && epsilon <= 1.0f))
    throw std::invalid_argument("epsilon must lie in [0, 1]");
  const std::unique_ptr<CheckpointAgent> p = load_checkpoint_agent(checkpoint);
  std::unique_ptr<nets::ThreadPool> pool;  // results do not depend on it (docs/nets.md)
  if (threads > 1) pool = std::make_unique<nets::ThreadPool>(threads);
  set_pool(*p->learner, pool.get());
  Env env;
  env_init(env, p->task, p->cfg.patch, kitchen_config_of(p->cfg));
  if (stages != nullptr) explore_stats_init(*stages, *env.model);
  return run_eval(*p->learner, env, 0, episodes, seed, epsilon, nullptr, 0, stages);
}

}  // namespace agent
