// Vector of kitchens on a fixed thread pool (see vector_env.h).
#include "python/src/vector_env.h"

#include <functional>
#include <string>

namespace python {

namespace {

constexpr std::size_t kEgoBytes = kitchen::kEgoSize * kitchen::kEgoSize;

// Pointers of row i in each output array.
ObsOut row(const VectorCore& v, const ObsOut& o, std::size_t i) {
  const std::size_t N = kitchen::kMaxVisible;
  const std::size_t pp = static_cast<std::size_t>(v.envs[0].cfg.patch) * v.envs[0].cfg.patch;
  ObsOut r;
  if (o.ego) r.ego = o.ego + i * kEgoBytes;
  if (o.patches) r.patches = o.patches + i * N * pp;
  if (o.mask) r.mask = o.mask + i * N;
  if (o.boxes) r.boxes = o.boxes + i * N * kBoxFields;
  if (o.loc) r.loc = o.loc + i * kitchen::kLocSize;
  if (o.oracle) r.oracle = o.oracle + i * N * kitchen::kOracleFeatures;
  if (o.action_mask) r.action_mask = o.action_mask + i * kNumActions;
  return r;
}

template <class T>
void put(T* a, std::size_t i, T value) {
  if (a) a[i] = value;
}

// Env i's part of the current job: a reset (actions == null), an autoreset, or a step.
void run_env(VectorCore& v, std::size_t i) {
  EnvCore& e = v.envs[i];
  const VectorOut& o = v.out;
  kitchen::StepResult r{};
  bool reset = false;
  if (v.actions == nullptr) {
    if (v.reset_from_chain)
      core_reset_next(e);
    else
      core_reset(e, v.reset_seed + i);
    reset = true;
  } else if (v.pending_reset[i]) {
    core_reset_next(e);
    reset = true;
  } else {
    r = core_step(e, static_cast<int>(v.actions[i]));
  }
  v.pending_reset[i] = reset ? 0 : (r.done ? 1 : 0);
  write_obs(e, row(v, o.obs, i));
  put(o.reward, i, reset ? 0.0f : r.reward);
  put<std::uint8_t>(o.terminated, i, !reset && r.done && !r.truncated);
  put<std::uint8_t>(o.truncated, i, !reset && r.truncated);
  put<std::uint8_t>(o.success, i, !reset && r.success);
  put<std::uint8_t>(o.autoreset, i, reset && v.actions != nullptr);
  put<std::uint8_t>(o.action_ok, i, !reset && r.action_ok);
  put(o.step, i, e.data->step_count);
  put(o.state_hash, i, state_hash(e));
}

// Worker w runs envs w, w + T, w + 2T, ...: a fixed assignment, though the bits of an env
// do not depend on which thread runs it.
void run_share(VectorCore& v, int w) {
  for (std::size_t i = static_cast<std::size_t>(w); i < v.envs.size();
       i += static_cast<std::size_t>(v.threads)) {
    try {
      run_env(v, i);
    } catch (const std::exception& ex) {
      v.errors[i] = ex.what();
    }
  }
}

void worker_loop(VectorCore& v, int w) {
  std::uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(v.mu);
      v.go.wait(lock, [&] { return v.quit || v.generation != seen; });
      if (v.quit) return;
      seen = v.generation;
    }
    run_share(v, w);
    {
      std::lock_guard<std::mutex> lock(v.mu);
      if (--v.running == 0) v.done.notify_one();
    }
  }
}

void run_job(VectorCore& v) {
  {
    std::lock_guard<std::mutex> lock(v.mu);
    v.running = v.threads - 1;
    ++v.generation;
  }
  v.go.notify_all();
  run_share(v, 0);
  {
    std::unique_lock<std::mutex> lock(v.mu);
    v.done.wait(lock, [&] { return v.running == 0; });
  }
  for (std::size_t i = 0; i < v.errors.size(); ++i)
    if (!v.errors[i].empty()) {
      const std::string msg = "env " + std::to_string(i) + ": " + v.errors[i];
      for (std::string& s : v.errors) s.clear();
      throw std::runtime_error(msg);
    }
}

}  // namespace

void vector_init(VectorCore& v, int num_envs, const EnvConfig& cfg, int threads) {
  if (num_envs < 1 || num_envs > kMaxEnvs)
    throw std::invalid_argument("num_envs must be in [1, " + std::to_string(kMaxEnvs) + "], got " +
                                std::to_string(num_envs));
  if (threads < 1 || threads > kMaxThreads)
    throw std::invalid_argument("threads must be in [1, " + std::to_string(kMaxThreads) +
                                "], got " + std::to_string(threads));
  v.envs.resize(static_cast<std::size_t>(num_envs));
  v.threads = threads < num_envs ? threads : num_envs;
  // one model for all; one renderer per worker, shared by the envs that worker steps
  const std::size_t T = static_cast<std::size_t>(v.threads);
  for (std::size_t i = 0; i < v.envs.size(); ++i)
    core_init(v.envs[i], cfg, i == 0 ? nullptr : v.envs[0].model,
              i < T ? nullptr : v.envs[i % T].renderer);
  v.pending_reset.assign(static_cast<std::size_t>(num_envs), 0);
  v.errors.assign(static_cast<std::size_t>(num_envs), std::string());
  for (int w = 1; w < v.threads; ++w) v.pool.emplace_back(worker_loop, std::ref(v), w);
}

void vector_reset(VectorCore& v, std::uint64_t seed, const VectorOut& out) {
  if (v.envs.empty()) throw std::logic_error("the vector environment is closed");
  v.actions = nullptr;
  v.reset_seed = seed;
  v.reset_from_chain = false;
  v.out = out;
  run_job(v);
}

void vector_reset_next(VectorCore& v, const VectorOut& out) {
  if (v.envs.empty()) throw std::logic_error("the vector environment is closed");
  for (const EnvCore& e : v.envs)
    if (!e.started) throw std::logic_error("the first reset needs a seed");
  v.actions = nullptr;
  v.reset_from_chain = true;
  v.out = out;
  run_job(v);
}

void vector_step(VectorCore& v, const std::int64_t* actions, const VectorOut& out) {
  if (v.envs.empty()) throw std::logic_error("the vector environment is closed");
  for (std::size_t i = 0; i < v.envs.size(); ++i) {
    if (!v.envs[i].started) throw std::logic_error("step before reset: call reset() first");
    if (!v.pending_reset[i] && (actions[i] < 0 || actions[i] >= kNumActions))
      throw std::out_of_range("env " + std::to_string(i) + ": action " +
                              std::to_string(actions[i]) + " is outside [0, " +
                              std::to_string(kNumActions) + ")");
  }
  v.actions = actions;
  v.out = out;
  run_job(v);
}

void vector_close(VectorCore& v) {
  {
    std::lock_guard<std::mutex> lock(v.mu);
    v.quit = true;
  }
  v.go.notify_all();
  for (std::thread& t : v.pool) t.join();
  v.pool.clear();
  v.envs.clear();
}

}  // namespace python
