// loadkit._loadkit: the C++ side of the Python package (python/loadkit wraps it).
//
//   import loadkit._loadkit as C
//   core = C.KitchenCore("fill-cup", 32, 500, True, False, "pixel-box", 2)
//   # task, patch, max_steps, pixels, oracle, visibility, layout
//   obs, info = core.reset(7); obs, reward, terminated, truncated, info = core.step(0)
//
// Every observation is copied into numpy arrays made for that call, so arrays handed out
// are never written again by the library; the C++ kitchen itself steps in fixed buffers.
// Vector steps run with the GIL released. C++ exceptions arrive as Python exceptions with
// the C++ message (std::invalid_argument -> ValueError, std::out_of_range -> IndexError,
// StateError -> loadkit.StateError, others -> RuntimeError).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>

#include "engine/fingerprint.h"
#include "kitchen/catalog.h"
#include "python/src/bindings.h"
#include "python/src/env_core.h"
#include "python/src/vector_env.h"

namespace py = pybind11;

namespace python {

kitchen::TaskId task_or_throw(const std::string& slug) {
  kitchen::TaskId t;
  if (!kitchen::parse_task(slug, &t))
    throw std::invalid_argument("unknown task '" + slug + "' (tasks: " + kitchen::task_list() +
                                ")");
  return t;
}

EnvConfig env_config(const std::string& task, int patch, int max_steps,
                     const std::string& visibility, int layout) {
  EnvConfig c;
  c.task = task_or_throw(task);
  c.patch = patch;
  c.max_steps = max_steps;
  if (!kitchen::parse_rendered_visibility(visibility, &c.visibility))
    throw std::invalid_argument("unknown visibility '" + visibility +
                                "' (expected pixel-box or rendered)");
  c.layout = layout;
  return c;
}

namespace {

constexpr int N = kitchen::kMaxVisible;

// Fresh arrays for `rows` observations (rows == 0: unbatched shapes).
struct ObsArrays {
  py::dict dict;
  ObsOut out;
  py::array_t<std::int8_t> action_mask;
};

template <class T>
py::array_t<T> make(py::ssize_t rows, std::vector<py::ssize_t> shape) {
  if (rows > 0) shape.insert(shape.begin(), rows);
  return py::array_t<T>(shape);
}

ObsArrays make_obs(int patch, bool pixels, bool oracle, py::ssize_t rows) {
  ObsArrays a;
  auto ego = make<std::uint8_t>(rows, {kitchen::kEgoSize, kitchen::kEgoSize});
  a.out.ego = ego.mutable_data();
  a.dict["ego"] = ego;
  if (pixels) {
    auto p = make<std::uint8_t>(rows, {N, patch, patch});
    a.out.patches = p.mutable_data();
    a.dict["patches"] = p;
  }
  auto mask = make<std::int8_t>(rows, {N});
  a.out.mask = mask.mutable_data();
  a.dict["mask"] = mask;
  auto boxes = make<std::int16_t>(rows, {N, kBoxFields});
  a.out.boxes = boxes.mutable_data();
  a.dict["boxes"] = boxes;
  auto loc = make<float>(rows, {kitchen::kLocSize});
  a.out.loc = loc.mutable_data();
  a.dict["loc"] = loc;
  if (oracle) {
    auto o = make<float>(rows, {N, kitchen::kOracleFeatures});
    a.out.oracle = o.mutable_data();
    a.dict["oracle"] = o;
  }
  a.action_mask = make<std::int8_t>(rows, {kNumActions});
  a.out.action_mask = a.action_mask.mutable_data();
  return a;
}

// One kitchen for KitchenEnv.
class KitchenCore {
 public:
  KitchenCore(const std::string& task, int patch, int max_steps, bool pixels, bool oracle,
              const std::string& visibility, int layout)
      : pixels_(pixels), oracle_(oracle) {
    if (!pixels && !oracle) throw std::invalid_argument("observation needs pixels or oracle");
    core_init(e_, env_config(task, patch, max_steps, visibility, layout));
  }

  py::tuple reset(std::uint64_t seed) {
    open();
    core_reset(e_, seed);
    return observation();
  }
  py::tuple reset_next() {
    open();
    core_reset_next(e_);
    return observation();
  }

  py::tuple step(int action) {
    open();
    const kitchen::StepResult r = core_step(e_, action);
    ObsArrays a = make_obs(e_.cfg.patch, pixels_, oracle_, 0);
    write_obs(e_, a.out);
    py::dict info = info_dict(a);
    info["action_ok"] = r.action_ok;
    info["failure"] = kitchen::failure_name(r.failure);
    return py::make_tuple(a.dict, static_cast<double>(r.reward), r.done && !r.truncated,
                          r.truncated, info);
  }

  // The current observation and info (after reset or set_state).
  py::tuple observation() {
    open();
    ObsArrays a = make_obs(e_.cfg.patch, pixels_, oracle_, 0);
    write_obs(e_, a.out);
    return py::make_tuple(a.dict, info_dict(a));
  }

  py::array_t<std::uint8_t> render() {
    open();
    py::array_t<std::uint8_t> rgb({kitchen::kImageSize, kitchen::kImageSize, 3});
    render_rgb(e_, rgb.mutable_data());
    return rgb;
  }

  py::bytes get_state() {
    open();
    const std::vector<std::uint8_t> s = python::get_state(e_);
    return py::bytes(reinterpret_cast<const char*>(s.data()), s.size());
  }
  void set_state(const py::bytes& b) {
    open();
    const std::string s = b;
    python::set_state(e_, reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  }

  void close() { e_ = EnvCore{}; }
  bool closed() const { return !e_.model; }
  bool episode_over() const { return e_.over; }
  bool started() const { return e_.started; }
  std::uint64_t state_hash() const { return e_.model ? python::state_hash(e_) : 0; }
  int patch() const { return e_.cfg.patch; }
  int max_steps() const { return e_.cfg.max_steps; }
  std::string task() const { return kitchen::task_slug(e_.cfg.task); }
  std::string visibility() const { return kitchen::visibility_name(e_.cfg.visibility); }
  int layout() const { return e_.cfg.layout; }

 private:
  void open() const {
    if (!e_.model) throw std::logic_error("the environment is closed");
  }
  py::dict info_dict(const ObsArrays& a) const {
    py::dict info;
    info["action_mask"] = a.action_mask;
    info["success"] = e_.data->success != 0;
    info["step"] = e_.data->step_count;
    info["state_hash"] = python::state_hash(e_);
    return info;
  }

  EnvCore e_;
  bool pixels_, oracle_;
};

// N kitchens for VectorKitchenEnv.
class VectorKitchenCore {
 public:
  VectorKitchenCore(int num_envs, const std::string& task, int patch, int max_steps, bool pixels,
                    bool oracle, const std::string& visibility, int layout, int threads)
      : pixels_(pixels), oracle_(oracle) {
    if (!pixels && !oracle) throw std::invalid_argument("observation needs pixels or oracle");
    vector_init(v_, num_envs, env_config(task, patch, max_steps, visibility, layout), threads);
  }
  ~VectorKitchenCore() { vector_close(v_); }

  py::tuple reset(std::uint64_t seed) {
    Batch b = batch();
    {
      py::gil_scoped_release nogil;
      vector_reset(v_, seed, b.out);
    }
    return py::make_tuple(b.obs.dict, b.info);
  }
  py::tuple reset_next() {
    Batch b = batch();
    {
      py::gil_scoped_release nogil;
      vector_reset_next(v_, b.out);
    }
    return py::make_tuple(b.obs.dict, b.info);
  }
  bool started() const { return !v_.envs.empty() && v_.envs[0].started; }

  py::tuple step(const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& a) {
    if (v_.envs.empty()) throw std::logic_error("the vector environment is closed");
    if (a.ndim() != 1 || a.shape(0) != static_cast<py::ssize_t>(v_.envs.size()))
      throw std::invalid_argument("actions must have shape (" + std::to_string(v_.envs.size()) +
                                  ",)");
    Batch b = batch();
    {
      py::gil_scoped_release nogil;
      vector_step(v_, a.data(), b.out);
    }
    return py::make_tuple(b.obs.dict, b.reward, b.terminated, b.truncated, b.info);
  }

  void close() { vector_close(v_); }
  int num_envs() const { return static_cast<int>(v_.envs.size()); }
  int threads() const { return v_.threads; }

 private:
  struct Batch {
    ObsArrays obs;
    VectorOut out;
    py::array_t<float> reward;
    py::array_t<bool> terminated, truncated;
    py::dict info;
  };
  Batch batch() {
    if (v_.envs.empty()) throw std::logic_error("the vector environment is closed");
    const py::ssize_t n = static_cast<py::ssize_t>(v_.envs.size());
    Batch b;
    b.obs = make_obs(v_.envs[0].cfg.patch, pixels_, oracle_, n);
    b.out.obs = b.obs.out;
    b.reward = py::array_t<float>(n);
    b.terminated = py::array_t<bool>(n);
    b.truncated = py::array_t<bool>(n);
    b.out.reward = b.reward.mutable_data();
    b.out.terminated = reinterpret_cast<std::uint8_t*>(b.terminated.mutable_data());
    b.out.truncated = reinterpret_cast<std::uint8_t*>(b.truncated.mutable_data());
    py::array_t<bool> success(n), autoreset(n), ok(n);
    py::array_t<std::uint32_t> step(n);
    py::array_t<std::uint64_t> hash(n);
    b.out.success = reinterpret_cast<std::uint8_t*>(success.mutable_data());
    b.out.autoreset = reinterpret_cast<std::uint8_t*>(autoreset.mutable_data());
    b.out.action_ok = reinterpret_cast<std::uint8_t*>(ok.mutable_data());
    b.out.step = step.mutable_data();
    b.out.state_hash = hash.mutable_data();
    b.info["action_mask"] = b.obs.action_mask;
    b.info["success"] = success;
    b.info["step"] = step;
    b.info["state_hash"] = hash;
    b.info["action_ok"] = ok;
    b.info["autoreset"] = autoreset;
    return b;
  }

  VectorCore v_;
  bool pixels_, oracle_;
};

}  // namespace
}  // namespace python

PYBIND11_MODULE(_loadkit, m) {
  using namespace python;
  m.doc() = "loadkit's kitchen, vector env, traces and policies (C++); use the loadkit package";
  py::register_exception<StateError>(m, "StateError", PyExc_ValueError);

  m.attr("NUM_ACTIONS") = kNumActions;
  m.attr("NUM_NAV_ACTIONS") = kitchen::kNumNavActions;
  m.attr("NUM_INTERACTIONS") = kitchen::kNumInteractions;
  m.attr("MAX_VISIBLE") = kitchen::kMaxVisible;
  m.attr("EGO_SIZE") = kitchen::kEgoSize;
  m.attr("IMAGE_SIZE") = kitchen::kImageSize;
  m.attr("LOC_SIZE") = kitchen::kLocSize;
  m.attr("ORACLE_FEATURES") = kitchen::kOracleFeatures;
  m.attr("NUM_OBJECT_TYPES") = kitchen::kNumObjectTypes;
  m.attr("ROOM_HALF") = kitchen::kRoomHalf;
  m.def("fingerprint", [] { return engine::hex64(engine::build_fingerprint().hash); });
  m.def("describe_build", [] { return engine::describe(engine::build_fingerprint()); });
  m.def("tasks", [] {
    std::vector<std::string> out;
    for (int t = 0; t < kitchen::kNumTasks; ++t)
      out.push_back(kitchen::task_slug(static_cast<kitchen::TaskId>(t)));
    return out;
  });
  m.def("action_name", [](int a) {
    if (a < 0 || a >= kNumActions)
      throw std::out_of_range("action " + std::to_string(a) + " is outside [0, " +
                              std::to_string(kNumActions) + ")");
    const kitchen::Action k = decode(a);
    std::string s = kitchen::action_type_name(k.type);
    if (!kitchen::is_navigation(k.type)) s += "(" + std::to_string(k.target) + ")";
    return s;
  });

  py::class_<KitchenCore>(m, "KitchenCore")
      .def(py::init<const std::string&, int, int, bool, bool, const std::string&, int>(),
           py::arg("task"), py::arg("patch"), py::arg("max_steps"), py::arg("pixels"),
           py::arg("oracle"), py::arg("visibility"), py::arg("layout"))
      .def("reset", &KitchenCore::reset)
      .def("reset_next", &KitchenCore::reset_next)
      .def("step", &KitchenCore::step)
      .def("observation", &KitchenCore::observation)
      .def("render", &KitchenCore::render)
      .def("get_state", &KitchenCore::get_state)
      .def("set_state", &KitchenCore::set_state)
      .def("close", &KitchenCore::close)
      .def_property_readonly("closed", &KitchenCore::closed)
      .def_property_readonly("episode_over", &KitchenCore::episode_over)
      .def_property_readonly("started", &KitchenCore::started)
      .def_property_readonly("state_hash", &KitchenCore::state_hash)
      .def_property_readonly("patch", &KitchenCore::patch)
      .def_property_readonly("max_steps", &KitchenCore::max_steps)
      .def_property_readonly("visibility", &KitchenCore::visibility)
      .def_property_readonly("layout", &KitchenCore::layout)
      .def_property_readonly("task", &KitchenCore::task);

  py::class_<VectorKitchenCore>(m, "VectorKitchenCore")
      .def(py::init<int, const std::string&, int, int, bool, bool, const std::string&, int, int>(),
           py::arg("num_envs"), py::arg("task"), py::arg("patch"), py::arg("max_steps"),
           py::arg("pixels"), py::arg("oracle"), py::arg("visibility"), py::arg("layout"),
           py::arg("threads"))
      .def("reset", &VectorKitchenCore::reset)
      .def("reset_next", &VectorKitchenCore::reset_next)
      .def_property_readonly("started", &VectorKitchenCore::started)
      .def("step", &VectorKitchenCore::step)
      .def("close", &VectorKitchenCore::close)
      .def_property_readonly("num_envs", &VectorKitchenCore::num_envs)
      .def_property_readonly("threads", &VectorKitchenCore::threads);

  bind_agent(m);
}
