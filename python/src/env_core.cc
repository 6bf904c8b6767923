// The Python package's kitchen (see env_core.h).
#include "python/src/env_core.h"

#include <cstring>

#include "agent/learner.h"
#include "engine/fingerprint.h"
#include "engine/hash.h"
#include "engine/rng.h"
#include "kitchen/data_check.h"
#include "kitchen/step.h"
#include "kitchen/trace.h"

namespace python {

namespace {

// Snapshot header, written field by field (no padding is ever hashed or stored).
constexpr char kStateMagic[8] = {'L', 'K', 'S', 'T', 'A', 'T', 'E', '\0'};
constexpr std::uint32_t kStateVersion = 2;  // 2: the kitchen byte (visibility, layout)
constexpr std::uint64_t kStateHashSeed = 0x4C4B5354415445ull;  // "LKSTATE"

struct StateHeader {
  char magic[8];
  std::uint32_t version;
  std::uint8_t task;
  std::uint8_t started;
  std::uint8_t over;
  std::uint8_t kitchen;  // EnvConfig visibility | layout << 4 (kitchen_byte)
  std::int32_t patch;
  std::int32_t max_steps;
  std::uint64_t fingerprint;
  std::uint64_t layout;
  std::uint64_t seed_chain;
  std::uint64_t data_bytes;
};
static_assert(sizeof(StateHeader) == 56, "StateHeader must stay free of implicit padding");

constexpr std::size_t kStateBytes = sizeof(StateHeader) + sizeof(kitchen::Data) + 8;

std::uint8_t kitchen_byte(const EnvConfig& c) {
  return static_cast<std::uint8_t>(static_cast<int>(c.visibility) | c.layout << 4);
}

void check_ready(const EnvCore& e) {
  if (!e.model) throw std::logic_error("the environment is closed");
}

}  // namespace

kitchen::Action decode(int action) {
  return agent::decode_action(action);
}

kitchen::KitchenConfig kitchen_config(const EnvConfig& cfg) {
  kitchen::KitchenConfig kc;
  kc.visibility = cfg.visibility;
  kc.layout = cfg.layout;
  kc.max_steps = cfg.max_steps;
  return kc;
}

void check_env_config(const EnvConfig& cfg) {
  if (cfg.patch != kitchen::kPatchSmall && cfg.patch != kitchen::kPatchLarge)
    throw std::invalid_argument("patch must be 32 or 64, got " + std::to_string(cfg.patch));
  if (cfg.max_steps < 1 || cfg.max_steps > 1000000)
    throw std::invalid_argument("max_steps must be in [1, 1000000], got " +
                                std::to_string(cfg.max_steps));
  if (!kitchen::renders_visible(cfg.visibility))
    throw std::invalid_argument("visibility must be rendered or pixel-box");
  kitchen::check_layout(cfg.layout);
}

void core_init(EnvCore& e, const EnvConfig& cfg, std::shared_ptr<const kitchen::Model> model,
               std::shared_ptr<kitchen::Renderer> renderer) {
  check_env_config(cfg);
  const kitchen::KitchenConfig kc = kitchen_config(cfg);
  e.cfg = cfg;
  if (model && (model->task != cfg.task || model->cfg.max_steps != cfg.max_steps ||
                model->cfg.visibility != kc.visibility || model->cfg.layout != kc.layout))
    throw std::invalid_argument("core_init: the shared model is of another configuration");
  e.model = model ? std::move(model)
                  : std::make_shared<const kitchen::Model>(kitchen::build_model(cfg.task, kc));
  e.data = std::make_unique<kitchen::Data>();
  kitchen::clear(*e.data);
  if (renderer && renderer->model != e.model.get())
    throw std::invalid_argument("core_init: the shared renderer is of another model");
  if (renderer) {
    e.renderer = std::move(renderer);
  } else {
    e.renderer = std::make_shared<kitchen::Renderer>();
    kitchen::renderer_init(*e.renderer, *e.model);
  }
  e.obs = std::make_unique<kitchen::Observation>();
  std::memset(e.obs.get(), 0, sizeof(kitchen::Observation));
  e.opt = kitchen::ObserveOptions{};
  e.opt.patch_size = cfg.patch;
  e.started = e.over = false;
}

namespace {
void reset_kitchen(EnvCore& e, std::uint64_t seed) {
  check_ready(e);
  kitchen::reset(*e.model, *e.data, seed);
  kitchen::observe(*e.model, *e.data, *e.renderer, *e.obs, e.opt);
  e.started = true;
  e.over = false;
}
}  // namespace

void core_reset(EnvCore& e, std::uint64_t seed) {
  reset_kitchen(e, seed);
  e.seed_chain = seed;
}

void core_reset_next(EnvCore& e) {
  check_ready(e);
  if (!e.started) throw std::logic_error("the first reset needs a seed");
  reset_kitchen(e, engine::splitmix64(e.seed_chain));
}

kitchen::StepResult core_step(EnvCore& e, int action) {
  check_ready(e);
  if (action < 0 || action >= kNumActions)
    throw std::out_of_range("action " + std::to_string(action) + " is outside [0, " +
                            std::to_string(kNumActions) + ")");
  if (!e.started) throw std::logic_error("step before reset: call reset() first");
  if (e.over) throw std::logic_error("the episode is over: call reset() before step()");
  const kitchen::StepResult r = kitchen::step(*e.model, *e.data, decode(action));
  kitchen::observe(*e.model, *e.data, *e.renderer, *e.obs, e.opt);
  e.over = r.done;
  return r;
}

void write_obs(const EnvCore& e, const ObsOut& out) {
  const kitchen::Observation& o = *e.obs;
  const int n = o.num_visible;
  constexpr int N = kitchen::kMaxVisible;
  if (out.ego) std::memcpy(out.ego, o.ego, sizeof o.ego);
  if (out.patches) {
    const std::size_t pp = static_cast<std::size_t>(e.cfg.patch) * e.cfg.patch;
    for (int k = 0; k < N; ++k) {
      if (k < n)
        std::memcpy(out.patches + k * pp, o.patches[k], pp);
      else
        std::memset(out.patches + k * pp, 0, pp);
    }
  }
  if (out.mask)
    for (int k = 0; k < N; ++k) out.mask[k] = k < n ? 1 : 0;
  if (out.boxes) {
    for (int k = 0; k < N; ++k) {
      std::int16_t* b = out.boxes + k * kBoxFields;
      const kitchen::Box z{0, 0, 0, 0};
      const kitchen::Box& s = k < n ? o.box[k] : z;
      b[0] = s.x0, b[1] = s.y0, b[2] = s.x1, b[3] = s.y1;
    }
  }
  if (out.loc) std::memcpy(out.loc, o.loc, sizeof o.loc);
  if (out.oracle) {
    for (int k = 0; k < N; ++k) {
      float* row = out.oracle + k * kitchen::kOracleFeatures;
      if (k < n)
        std::memcpy(row, o.oracle[k], sizeof o.oracle[k]);
      else
        std::memset(row, 0, sizeof o.oracle[k]);
    }
  }
  if (out.action_mask) {
    for (int a = 0; a < kNumActions; ++a) {
      const int k = (a - kitchen::kNumNavActions) / kitchen::kNumInteractions;
      out.action_mask[a] = a < kitchen::kNumNavActions || k < n ? 1 : 0;
    }
  }
}

void render_rgb(EnvCore& e, std::uint8_t* rgb) {
  check_ready(e);
  if (!e.started) throw std::logic_error("render before reset: call reset() first");
  kitchen::render(*e.model, *e.data, *e.renderer, rgb);
}

std::uint64_t state_hash(const EnvCore& e) {
  return kitchen::hash(*e.data);
}

std::vector<std::uint8_t> get_state(const EnvCore& e) {
  check_ready(e);
  StateHeader h;
  std::memset(&h, 0, sizeof h);
  std::memcpy(h.magic, kStateMagic, sizeof h.magic);
  h.version = kStateVersion;
  h.task = static_cast<std::uint8_t>(e.cfg.task);
  h.started = e.started ? 1 : 0;
  h.over = e.over ? 1 : 0;
  h.kitchen = kitchen_byte(e.cfg);
  h.patch = e.cfg.patch;
  h.max_steps = e.cfg.max_steps;
  h.fingerprint = engine::build_fingerprint().hash;
  h.layout = kitchen::trace_layout_hash();
  h.seed_chain = e.seed_chain;
  h.data_bytes = sizeof(kitchen::Data);
  std::vector<std::uint8_t> out(kStateBytes);
  std::memcpy(out.data(), &h, sizeof h);
  std::memcpy(out.data() + sizeof h, e.data.get(), sizeof(kitchen::Data));
  const std::uint64_t sum = engine::hash_bytes(out.data(), kStateBytes - 8, kStateHashSeed);
  std::memcpy(out.data() + kStateBytes - 8, &sum, 8);
  return out;
}

void set_state(EnvCore& e, const std::uint8_t* bytes, std::size_t size) {
  check_ready(e);
  if (size != kStateBytes)
    throw StateError("not a state of this build: " + std::to_string(size) + " bytes, expected " +
                     std::to_string(kStateBytes));
  StateHeader h;
  std::memcpy(&h, bytes, sizeof h);
  if (std::memcmp(h.magic, kStateMagic, sizeof h.magic) != 0)
    throw StateError("not a loadkit environment state (bad magic)");
  if (h.version != kStateVersion)
    throw StateError("state version " + std::to_string(h.version) + ", this build reads " +
                     std::to_string(kStateVersion));
  if (h.fingerprint != engine::build_fingerprint().hash ||
      h.layout != kitchen::trace_layout_hash() || h.data_bytes != sizeof(kitchen::Data))
    throw StateError("state from another build (fingerprint " + engine::hex64(h.fingerprint) +
                     ", this build " + engine::hex64(engine::build_fingerprint().hash) + ")");
  if (h.task != static_cast<std::uint8_t>(e.cfg.task) || h.patch != e.cfg.patch ||
      h.max_steps != e.cfg.max_steps || h.kitchen != kitchen_byte(e.cfg)) {
    const char* task = h.task < kitchen::kNumTasks
                           ? kitchen::task_slug(static_cast<kitchen::TaskId>(h.task))
                           : "?";
    const auto vis = static_cast<kitchen::Visibility>(h.kitchen & 0xF);
    const char* vis_name = (h.kitchen & 0xF) <= 2 ? kitchen::visibility_name(vis) : "?";
    throw StateError(std::string("state of another environment (task ") + task + ", patch " +
                     std::to_string(h.patch) + ", max_steps " + std::to_string(h.max_steps) + ", " +
                     vis_name + ", layout " + std::to_string(h.kitchen >> 4) +
                     "; this one: " + kitchen::task_slug(e.cfg.task) + ", " +
                     std::to_string(e.cfg.patch) + ", " + std::to_string(e.cfg.max_steps) + ", " +
                     kitchen::visibility_name(e.cfg.visibility) + ", layout " +
                     std::to_string(e.cfg.layout) + ")");
  }
  std::uint64_t sum;
  std::memcpy(&sum, bytes + kStateBytes - 8, 8);
  if (sum != engine::hash_bytes(bytes, kStateBytes - 8, kStateHashSeed))
    throw StateError("state bytes are damaged (checksum mismatch)");
  if (h.started > 1 || h.over > 1 || (h.over && !h.started))
    throw StateError("state bytes hold no valid environment state (its flags)");
  // the checksum proves the bytes are the ones written, not that they hold a kitchen state
  auto d = std::make_unique<kitchen::Data>();
  std::memcpy(d.get(), bytes + sizeof h, sizeof(kitchen::Data));
  std::string why;
  if (!h.started) {  // before the first reset the Data is as core_init cleared it
    kitchen::Data zero;
    kitchen::clear(zero);
    if (std::memcmp(&zero, d.get(), sizeof zero) != 0)
      throw StateError("state bytes hold no valid environment state (data before a reset)");
  } else if (!kitchen::check_data(*e.model, *d, &why)) {
    throw StateError("state bytes hold no valid kitchen state: " + why);
  }
  // observe() rewrites what it derives from the scene (the visible list): a state whose
  // derived fields are not the view's is refused, and the environment keeps its state
  const auto prev = std::make_unique<kitchen::Data>(*e.data);
  const std::uint64_t prev_chain = e.seed_chain;
  const bool prev_started = e.started, prev_over = e.over;
  *e.data = *d;
  e.seed_chain = h.seed_chain;
  e.started = h.started != 0;
  e.over = h.over != 0;
  if (!e.started) return;
  kitchen::observe(*e.model, *e.data, *e.renderer, *e.obs, e.opt);
  if (std::memcmp(e.data.get(), d.get(), sizeof(kitchen::Data)) == 0) return;
  *e.data = *prev;
  e.seed_chain = prev_chain;
  e.started = prev_started;
  e.over = prev_over;
  if (e.started) kitchen::observe(*e.model, *e.data, *e.renderer, *e.obs, e.opt);
  throw StateError("state bytes hold no valid kitchen state: its visible list is not the view's");
}

}  // namespace python
