// _loadkit's agent side: trained policies, trace files, and the C++ half of the bench.
//
//   p = C.Policy("runs/x/checkpoint.bin", 0)            # seed of the epsilon draws
//   a = p.act(ego, loc, mask, patches, oracle, 0.0)     # greedy action index
//   C.record("fill-cup", 7, [0, 6, 6], "x.trace", 32, 500)
//   C.replay("x.trace", False)["divergences"]            # 0
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cstring>
#include <ctime>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "agent/agents.h"
#include "agent/env.h"
#include "agent/learner.h"
#include "agent/policy.h"
#include "engine/fingerprint.h"
#include "engine/rng.h"
#include "kitchen/replay.h"
#include "kitchen/trace.h"
#include "kitchen/trace_file.h"
#include "python/src/bindings.h"
#include "python/src/env_core.h"
#include "python/src/vector_env.h"

namespace py = pybind11;

namespace python {
namespace {

using U8 = py::array_t<std::uint8_t, py::array::c_style>;
using I8 = py::array_t<std::int8_t, py::array::c_style>;
using F32 = py::array_t<float, py::array::c_style>;

// A run checkpoint's agent acting on observations of this package's env.
class Policy {
 public:
  Policy(const std::string& path, std::uint64_t seed)
      : p_(agent::load_checkpoint_agent(path)),
        rng_(engine::Rng::from_seed(seed, 0x707974686f6eull /* "python" */)),
        obs_(std::make_unique<kitchen::Observation>()) {
    std::memset(obs_.get(), 0, sizeof(kitchen::Observation));
  }

  int act(const U8& ego, const F32& loc, const I8& mask, const py::object& patches,
          const py::object& oracle, float epsilon) {
    if (!(epsilon >= 0.0f && epsilon <= 1.0f))
      throw std::invalid_argument("epsilon must lie in [0, 1]");
    const agent::FrameView f = frame(ego, loc, mask, patches, oracle);
    return agent::choose(*p_->learner, f, epsilon, rng_, nullptr).action;
  }

  // Q values in action order; actions on absent objects are -inf.
  py::array_t<float> q_values(const U8& ego, const F32& loc, const I8& mask,
                              const py::object& patches, const py::object& oracle) {
    const agent::FrameView f = frame(ego, loc, mask, patches, oracle);
    float q[kNumActions];
    const int count = agent::q_values(*p_->learner, f, q);
    py::array_t<float> out(kNumActions);
    float* o = out.mutable_data();
    const int valid = agent::num_actions(count);
    for (int a = 0; a < kNumActions; ++a)
      o[a] = a < valid ? q[a] : -std::numeric_limits<float>::infinity();
    return out;
  }

  std::string task() const { return p_->cfg.task; }
  std::string agent_slug() const { return p_->cfg.agent; }
  std::string preset() const { return p_->cfg.preset; }
  int patch() const { return p_->cfg.patch; }
  std::string visibility() const { return p_->cfg.visibility; }
  int layout() const { return p_->cfg.layout; }
  bool uses_pixels() const { return agent::uses_pixels(p_->learner->spec); }

 private:
  // Copies the arrays into an Observation, so the network reads exactly the env's layout.
  agent::FrameView frame(const U8& ego, const F32& loc, const I8& mask, const py::object& patches,
                         const py::object& oracle) {
    constexpr int N = kitchen::kMaxVisible;
    if (ego.size() != kitchen::kEgoSize * kitchen::kEgoSize)
      throw std::invalid_argument("ego must hold 84 x 84 pixels");
    if (loc.size() != kitchen::kLocSize) throw std::invalid_argument("loc must hold 6 floats");
    if (mask.size() != N) throw std::invalid_argument("mask must hold 20 entries");
    int count = 0;
    while (count < N && mask.data()[count] != 0) ++count;
    for (int k = count; k < N; ++k)
      if (mask.data()[k] != 0)
        throw std::invalid_argument("mask must list the present objects first (1s, then 0s)");
    kitchen::Observation& o = *obs_;
    std::memcpy(o.ego, ego.data(), sizeof o.ego);
    std::memcpy(o.loc, loc.data(), sizeof o.loc);
    o.num_visible = count;
    o.patch_size = p_->cfg.patch;
    if (uses_pixels()) {
      if (patches.is_none())
        throw std::invalid_argument("this policy sees object patches: pass observation 'pixels'");
      const U8 pa = patches.cast<U8>();
      const std::size_t pp = static_cast<std::size_t>(p_->cfg.patch) * p_->cfg.patch;
      if (pa.size() != static_cast<py::ssize_t>(N * pp))
        throw std::invalid_argument("patches must be 20 x " + std::to_string(p_->cfg.patch) +
                                    " x " + std::to_string(p_->cfg.patch) +
                                    " (the policy's patch size)");
      for (int k = 0; k < N; ++k) std::memcpy(o.patches[k], pa.data() + k * pp, pp);
    } else {
      if (oracle.is_none())
        throw std::invalid_argument(
            "this policy sees ground-truth features: pass observation 'oracle'");
      const F32 or_ = oracle.cast<F32>();
      if (or_.size() != N * kitchen::kOracleFeatures)
        throw std::invalid_argument("oracle must be 20 x 14 floats");
      std::memcpy(o.oracle, or_.data(), sizeof o.oracle);
    }
    return agent::observation_frame(o);
  }

  std::unique_ptr<agent::CheckpointAgent> p_;
  engine::Rng rng_;
  std::unique_ptr<kitchen::Observation> obs_;
};

kitchen::TraceHeader header_for(const EnvConfig& env, std::uint64_t seed) {
  check_env_config(env);
  kitchen::TraceHeader h = kitchen::trace_header(env.task, kitchen_config(env), seed);
  h.patch_size = env.patch;
  h.policy = kitchen::TracePolicy::Agent;
  std::snprintf(h.producer, sizeof h.producer, "%s", "python");
  return h;
}

// Steps `actions` from reset(seed) as KitchenEnv does; a finished episode restarts with the
// next seed of the chain (flag kStepReset in the trace).
py::dict record(const std::string& task, std::uint64_t seed,
                const std::vector<std::int64_t>& actions, const std::string& path, int patch,
                int max_steps, const std::string& visibility, int layout) {
  if (actions.empty() || actions.size() > kitchen::kMaxTraceSteps)
    throw std::invalid_argument("actions must hold 1.." + std::to_string(kitchen::kMaxTraceSteps) +
                                " steps, got " + std::to_string(actions.size()));
  for (std::size_t k = 0; k < actions.size(); ++k)
    if (actions[k] < 0 || actions[k] >= kNumActions)
      throw std::out_of_range("action " + std::to_string(actions[k]) + " at step " +
                              std::to_string(k) + " is outside [0, " + std::to_string(kNumActions) +
                              ")");
  const kitchen::TraceHeader h =
      header_for(env_config(task, patch, max_steps, visibility, layout), seed);
  auto sim = kitchen::make_trace_sim(h);
  kitchen::TraceRecorder rec(h);
  kitchen::sim_reset(*sim, seed);
  rec.begin(sim->d, &sim->obs);
  std::uint64_t chain = seed;
  int resets = 0;
  for (const std::int64_t a : actions) {
    std::uint8_t flags = 0;
    std::uint64_t reset_seed = 0;
    if (sim->d.done) {
      reset_seed = engine::splitmix64(chain);
      kitchen::sim_reset(*sim, reset_seed);
      flags = kitchen::kStepReset;
      ++resets;
    }
    const kitchen::Action act = decode(static_cast<int>(a));
    kitchen::sim_step(*sim, act);
    rec.add(sim->d, &sim->obs, act, flags, reset_seed);
  }
  kitchen::save_trace(rec.trace(), path);
  py::dict out;
  out["steps"] = actions.size();
  out["resets"] = resets;
  out["final_hash"] = kitchen::hash(sim->d);
  return out;
}

kitchen::Trace load_or_throw(const std::string& path, bool any_build) {
  kitchen::Trace t;
  std::string err;
  if (!kitchen::load_trace(path, &t, &err)) throw std::invalid_argument(err);
  const std::uint64_t mine = engine::build_fingerprint().hash;
  if (t.header.fingerprint != mine && !any_build)
    throw StateError(path + ": recorded by another build (fingerprint " +
                     engine::hex64(t.header.fingerprint) + ", this build " + engine::hex64(mine) +
                     "); any_build=True replays it anyway");
  return t;
}

py::dict replay(const std::string& path, bool any_build) {
  const kitchen::Trace t = load_or_throw(path, any_build);
  kitchen::ReplayResult r;
  {
    py::gil_scoped_release nogil;
    r = kitchen::replay_trace(t, kitchen::ReplayOptions{});
  }
  py::dict out;
  out["steps"] = r.steps;
  out["divergences"] = r.diverged ? 1 : 0;
  out["step"] = r.step;
  out["data_differs"] = r.data_differs;
  out["obs_differs"] = r.obs_differs;
  out["num_fields"] = r.num_fields;
  out["first_field"] = r.first_field;
  out["report"] = r.report;
  return out;
}

// A trace's header and steps: (type, target, reset_seed or None) per step.
py::dict read_trace(const std::string& path, bool any_build) {
  const kitchen::Trace t = load_or_throw(path, any_build);
  py::dict out;
  out["task"] = kitchen::task_slug(t.header.task);
  out["seed"] = t.header.seed;
  out["patch"] = t.header.patch_size;
  out["max_steps"] = t.header.cfg.max_steps;
  out["rendered"] = kitchen::renders_visible(t.header.cfg.visibility);
  out["visibility"] = kitchen::visibility_name(t.header.cfg.visibility);
  out["layout"] = t.header.cfg.layout;
  out["end_on_success"] = t.header.cfg.end_on_success;
  out["policy"] = kitchen::trace_policy_name(t.header.policy);
  out["initial_hash"] = t.initial_data_hash;
  py::list steps;
  for (const kitchen::TraceStep& s : t.steps) {
    py::object reset = py::none();
    if (s.flags & kitchen::kStepReset) reset = py::int_(s.reset_seed);
    steps.append(py::make_tuple(s.action.type, s.action.target, reset, s.data_hash));
  }
  out["steps"] = steps;
  return out;
}

double thread_cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The same steps as the Python bench, in C++ only: outputs go to buffers allocated once.
py::dict bench_core(const std::string& task, int patch, int threads,
                    const py::array_t<std::int64_t, py::array::c_style>& actions,
                    std::uint64_t seed) {
  if (actions.ndim() != 2) throw std::invalid_argument("actions must be [steps, num_envs]");
  const int steps = static_cast<int>(actions.shape(0)), n = static_cast<int>(actions.shape(1));
  VectorCore v;
  vector_init(v, n, EnvConfig{task_or_throw(task), patch, 500}, threads);
  const std::size_t N = kitchen::kMaxVisible;
  std::vector<std::uint8_t> ego(n * kitchen::kEgoSize * kitchen::kEgoSize),
      pat(n * N * patch * patch), flags(5 * n);
  std::vector<std::int8_t> mask(n * N), amask(n * kNumActions);
  std::vector<std::int16_t> boxes(n * N * kBoxFields);
  std::vector<float> loc(n * kitchen::kLocSize), reward(n);
  std::vector<std::uint32_t> step(n);
  std::vector<std::uint64_t> hash(n);
  VectorOut out;
  out.obs =
      ObsOut{ego.data(), pat.data(), mask.data(), boxes.data(), loc.data(), nullptr, amask.data()};
  out.reward = reward.data();
  out.terminated = &flags[0];
  out.truncated = &flags[n];
  out.success = &flags[2 * n];
  out.autoreset = &flags[3 * n];
  out.action_ok = &flags[4 * n];
  out.step = step.data();
  out.state_hash = hash.data();
  double wall = 0, cpu = 0;
  {
    py::gil_scoped_release nogil;
    vector_reset(v, seed, out);
    const double c0 = thread_cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < steps; ++s)
      vector_step(v, actions.data() + static_cast<std::size_t>(s) * n, out);
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu = thread_cpu_seconds() - c0;
    vector_close(v);
  }
  py::dict r;
  r["seconds"] = wall;
  r["cpu_seconds"] = cpu;  // of the calling thread (all the work when threads == 1)
  r["steps"] = static_cast<long>(steps) * n;
  return r;
}

}  // namespace

void bind_agent(py::module_& m) {
  py::class_<Policy>(m, "Policy")
      .def(py::init<const std::string&, std::uint64_t>(), py::arg("path"), py::arg("seed"))
      .def("act", &Policy::act)
      .def("q_values", &Policy::q_values)
      .def_property_readonly("task", &Policy::task)
      .def_property_readonly("agent", &Policy::agent_slug)
      .def_property_readonly("preset", &Policy::preset)
      .def_property_readonly("visibility", &Policy::visibility)
      .def_property_readonly("layout", &Policy::layout)
      .def_property_readonly("patch", &Policy::patch)
      .def_property_readonly("uses_pixels", &Policy::uses_pixels);
  m.def("record", &record, py::arg("task"), py::arg("seed"), py::arg("actions"), py::arg("path"),
        py::arg("patch"), py::arg("max_steps"), py::arg("visibility"), py::arg("layout"));
  m.def("replay", &replay, py::arg("path"), py::arg("any_build"));
  m.def("read_trace", &read_trace, py::arg("path"), py::arg("any_build"));
  m.def("bench_core", &bench_core, py::arg("task"), py::arg("patch"), py::arg("threads"),
        py::arg("actions"), py::arg("seed"));
}

}  // namespace python
