// N kitchens stepped together on a fixed pool of threads, outputs stacked by env index.
//
//   python::VectorCore v;
//   python::vector_init(v, /*num_envs=*/16, cfg, /*threads=*/2);   // pool started here
//   python::vector_reset(v, /*seed=*/0);      // env i: kitchen seed 0 + i
//   python::VectorOut out = ...;              // row i of every array belongs to env i
//   python::vector_step(v, actions, out);     // no Python, no heap: call without the GIL
//
// Autoreset is Gymnasium 1.0's default "next step" mode: the step on which env i's episode
// ends reports it (terminated or truncated); the next vector_step ignores env i's action,
// resets it with the next seed of its chain (SplitMix64, as a single env's unseeded
// reset()) and reports the first observation with reward 0, not terminated, not
// truncated, and autoreset[i] = 1. Env i is always stepped by worker i % threads; the envs
// share one immutable model, and the envs of one worker share its renderer (a renderer
// keeps nothing between frames, and one renderer's buffers stay in cache, where 16 would
// not). Each env owns its data and observation, so the bits of env i are those of a single
// env with seed + i whatever the thread count.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "python/src/env_core.h"

namespace python {

// Threads per vector env: a pool larger than this is refused (the machine has far fewer
// cores; more threads than envs are never started).
inline constexpr int kMaxThreads = 64;
// Environments per vector env: each holds a renderer (a few MB); past it init throws.
inline constexpr int kMaxEnvs = 4096;

// Row i of each array is env i (sizes of ObsOut per row); null arrays are skipped.
struct VectorOut {
  ObsOut obs;                           // pointers to row 0; rows are contiguous
  float* reward = nullptr;              // [N]
  std::uint8_t* terminated = nullptr;   // [N] success
  std::uint8_t* truncated = nullptr;    // [N] time limit
  std::uint8_t* success = nullptr;      // [N]
  std::uint8_t* autoreset = nullptr;    // [N] this step was a reset of env i
  std::uint8_t* action_ok = nullptr;    // [N]
  std::uint32_t* step = nullptr;        // [N] step index of the episode after the call
  std::uint64_t* state_hash = nullptr;  // [N]
};

struct VectorCore {
  std::vector<EnvCore> envs;
  std::vector<std::uint8_t> pending_reset;  // episode ended: reset on the next step
  int threads = 1;
  // the pool: workers 1..threads-1 (the calling thread is worker 0)
  std::vector<std::thread> pool;
  std::mutex mu;
  std::condition_variable go, done;
  std::uint64_t generation = 0;
  int running = 0;
  bool quit = false;
  // the job of the current generation
  const std::int64_t* actions = nullptr;  // null: reset job
  std::uint64_t reset_seed = 0;
  bool reset_from_chain = false;  // reset job: env i takes the next seed of its own chain
  VectorOut out;
  std::vector<std::string> errors;  // per env: an exception's message ("" = none)
};

// Builds num_envs kitchens and starts threads - 1 workers. std::invalid_argument for
// counts out of range.
void vector_init(VectorCore& v, int num_envs, const EnvConfig& cfg, int threads);
// Resets env i with seed + i and writes the first observations.
void vector_reset(VectorCore& v, std::uint64_t seed, const VectorOut& out);
// Resets every env with the next seed of its chain (an unseeded reset of a single env).
void vector_reset_next(VectorCore& v, const VectorOut& out);
// One step of every env (see the header comment); actions[i] for env i. Throws
// std::out_of_range (naming the env) before stepping anything when an action is out of range.
void vector_step(VectorCore& v, const std::int64_t* actions, const VectorOut& out);
// Stops the pool (idempotent).
void vector_close(VectorCore& v);

}  // namespace python
