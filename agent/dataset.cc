// The interaction dataset: scripted sequences with teleport navigation, random play and
// labels from the oracle features (see dataset.h; its file format: dataset_file.cc).
#include "agent/dataset.h"

#include <cstring>
#include <memory>
#include <set>
#include <stdexcept>

#include "kitchen/observation.h"
#include "kitchen/rules.h"
#include "kitchen/scenarios.h"
#include "kitchen/step.h"
#include "kitchen/teleport.h"
#include "kitchen/visibility.h"

namespace agent {

namespace {

using kitchen::ActionType;
using kitchen::ObjectType;

namespace feature = kitchen::oracle;  // oracle feature indices
// bit k of props <- feature kPropFeature[k]; order = kPropertyNames
constexpr int kPropFeature[kNumProperties] = {
    feature::kOpen,   feature::kToggled,          feature::kCooked,
    feature::kSliced, feature::kFilledWithLiquid, feature::kDirty};

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Renders frames and records tuples for one kitchen.
struct Recorder {
  Dataset& ds;
  const kitchen::Model& m;
  kitchen::Data& d;
  kitchen::Renderer& renderer;
  kitchen::Observation& obs;
  int kitchen_id;
  Source source;
  std::int64_t current = -1;  // frame of the current state, -1 when it must be rendered

  std::uint32_t frame() {
    if (current >= 0) return static_cast<std::uint32_t>(current);
    kitchen::ObserveOptions opt;
    opt.patch_size = ds.patch_size;
    kitchen::observe(m, d, renderer, obs, opt);
    Frame f{};
    f.first_object = static_cast<std::uint32_t>(ds.objects.size());
    f.num_objects = static_cast<std::uint16_t>(obs.num_visible);
    f.kitchen = static_cast<std::uint8_t>(kitchen_id);
    f.source = static_cast<std::uint8_t>(source);
    const std::size_t pp = static_cast<std::size_t>(ds.patch_size) * ds.patch_size;
    for (int k = 0; k < obs.num_visible; ++k) {
      float feat[kitchen::kOracleFeatures];
      const int id = d.visible[k];
      kitchen::oracle_features(m, d, id, feat);
      ObjectSample o{};
      o.object_id = static_cast<std::uint16_t>(id);
      o.category = static_cast<std::uint8_t>(feat[feature::kCategory]);
      for (int b = 0; b < kNumProperties; ++b)
        if (feat[kPropFeature[b]] > 0.5f) o.props |= static_cast<std::uint8_t>(1u << b);
      if (feat[feature::kInsideOf] > 0.5f) o.contain |= 1u;
      if (feat[feature::kContains] > 0.5f) o.contain |= 2u;
      ds.objects.push_back(o);
      ds.patches.insert(ds.patches.end(), obs.patch(k), obs.patch(k) + pp);
    }
    ds.frames.push_back(f);
    current = static_cast<std::int64_t>(ds.frames.size() - 1);
    return static_cast<std::uint32_t>(current);
  }

  kitchen::StepResult act(kitchen::Action a, std::uint32_t sequence) {
    Tuple t{};
    t.before = frame();
    const kitchen::StepResult r = kitchen::step(m, d, a);
    current = -1;
    t.after = frame();
    t.sequence = sequence;
    t.action = a.type;
    t.target = a.target;
    t.ok = r.action_ok ? 1 : 0;
    t.source = static_cast<std::uint8_t>(source);
    ds.tuples.push_back(t);
    return r;
  }
};

// One step of a scripted sequence.
enum class OpKind : std::uint8_t { Teleport, Act, Wait };
struct Op {
  OpKind kind;
  ActionType action;
  int id;
  bool optional = false;  // inspection after the goal: a failure ends the script, not its success
};
using Ops = std::vector<Op>;

struct Manifestation {
  TaskKind kind;
  int x, y, z;  // object ids (-1 unused)
  std::string name;
};

std::uint16_t flags_of(const kitchen::Model& m, int id) {
  return kitchen::catalog(m.objects[id].type).flags;
}
const char* tname(const kitchen::Model& m, int id) {
  return kitchen::type_name(m.objects[id].type);
}
bool is_heat_source(ObjectType t) {
  return t == ObjectType::StoveBurner || t == ObjectType::Microwave || t == ObjectType::Toaster;
}
bool is_receptacle(const kitchen::Model& m, int id) {
  return (flags_of(m, id) & kitchen::kReceptacle) && !m.objects[id].regions.empty();
}

// Every manifestation of the seven abstract tasks over the interactable, initially present
// objects of one kitchen, in a fixed order (kind, then x, y, z ascending ids).
std::vector<Manifestation> enumerate(const kitchen::Model& m) {
  std::vector<int> ids;
  for (int i = 0; i < m.num_objects; ++i)
    if (m.objects[i].interactable && m.objects[i].initially_active) ids.push_back(i);
  std::vector<Manifestation> out;
  const auto has = [&](int id, std::uint16_t f) { return (flags_of(m, id) & f) != 0; };
  for (int x : ids)
    if (has(x, kitchen::kPickupable)) out.push_back({TaskKind::Pickup, x, -1, -1, ""});
  for (int x : ids)
    if (has(x, kitchen::kToggleable)) out.push_back({TaskKind::ToggleOn, x, -1, -1, ""});
  for (int x : ids)
    if (has(x, kitchen::kOpenable)) out.push_back({TaskKind::Open, x, -1, -1, ""});
  for (int x : ids)  // fill X with Y: put X into the water source Y, then fill
    if (has(x, kitchen::kFillable) && has(x, kitchen::kPickupable))
      for (int y : ids)
        if (y != x && is_receptacle(m, y)) out.push_back({TaskKind::Fill, x, y, -1, ""});
  for (int x : ids)
    if (has(x, kitchen::kPickupable))
      for (int y : ids)
        if (y != x && is_receptacle(m, y)) out.push_back({TaskKind::Place, x, y, -1, ""});
  for (int x : ids)  // slice X with Y: any held object; only the knife cuts
    if (has(x, kitchen::kSliceable) || has(x, kitchen::kBreakable))
      for (int y : ids)
        if (y != x && has(y, kitchen::kPickupable)) out.push_back({TaskKind::Slice, x, y, -1, ""});
  for (int x : ids)  // cook X in Y on Z: a movable receptacle Y on a heat source Z
    if (has(x, kitchen::kCookable) && has(x, kitchen::kPickupable))
      for (int y : ids)
        if (y != x && is_receptacle(m, y) && has(y, kitchen::kPickupable))
          for (int z : ids)
            if (is_heat_source(m.objects[z].type)) out.push_back({TaskKind::Cook, x, y, z, ""});
  for (Manifestation& f : out) {
    f.name = std::string(task_kind_name(f.kind)) + " " + tname(m, f.x);
    if (f.kind == TaskKind::Fill) f.name += std::string(" with ") + tname(m, f.y);
    if (f.kind == TaskKind::Place) f.name += std::string(" in ") + tname(m, f.y);
    if (f.kind == TaskKind::Slice) f.name += std::string(" with ") + tname(m, f.y);
    if (f.kind == TaskKind::Cook)
      f.name += std::string(" in ") + tname(m, f.y) + " on " + tname(m, f.z);
  }
  return out;
}

// The action sequence of a manifestation (docs/probe.md "Scripted sequences").
Ops script(const kitchen::Model& m, const Manifestation& f) {
  Ops o;
  const auto tp = [&](int id) { o.push_back({OpKind::Teleport, ActionType::MoveAhead, id}); };
  const auto act = [&](ActionType a, int id) { o.push_back({OpKind::Act, a, id}); };
  const auto open_if = [&](int id) {
    if (flags_of(m, id) & kitchen::kOpenable) act(ActionType::Open, id);
  };
  switch (f.kind) {
    case TaskKind::Pickup:
      tp(f.x), act(ActionType::Pickup, f.x);
      break;
    case TaskKind::ToggleOn:
      tp(f.x), act(ActionType::ToggleOn, f.x);
      break;
    case TaskKind::Open:
      tp(f.x), act(ActionType::Open, f.x);
      break;
    case TaskKind::Fill:
      tp(f.x), act(ActionType::Pickup, f.x), tp(f.y), open_if(f.y), act(ActionType::Put, f.y);
      act(ActionType::Fill, f.x);
      // look at the filled object where it stands (a held object is not in the observation)
      o.push_back({OpKind::Wait, ActionType::LookDown, kInspectSteps, true});
      break;
    case TaskKind::Place:
      tp(f.x), act(ActionType::Pickup, f.x), tp(f.y), open_if(f.y), act(ActionType::Put, f.y);
      break;
    case TaskKind::Slice:
      tp(f.y), act(ActionType::Pickup, f.y), tp(f.x), act(ActionType::Slice, f.x);
      break;
    case TaskKind::Cook: {
      tp(f.x), act(ActionType::Pickup, f.x), tp(f.y), act(ActionType::Put, f.y);
      tp(f.y), act(ActionType::Pickup, f.y), tp(f.z), open_if(f.z), act(ActionType::Put, f.z);
      if (flags_of(m, f.z) & kitchen::kOpenable) act(ActionType::Close, f.z);
      // a burner is lit by its knob; the microwave and the toaster are toggled themselves
      const int sw =
          m.objects[f.z].type == ObjectType::StoveBurner && m.objects[f.z].link != kitchen::kNone
              ? m.objects[f.z].link
              : f.z;
      tp(sw), act(ActionType::ToggleOn, sw);
      o.push_back({OpKind::Wait, ActionType::LookDown, kitchen::kCookSteps});
      // go and look at the cooked object (opening the heat source it was closed into)
      if (flags_of(m, f.z) & kitchen::kOpenable) {
        o.push_back({OpKind::Teleport, ActionType::MoveAhead, f.z, true});
        o.push_back({OpKind::Act, ActionType::Open, f.z, true});
      }
      o.push_back({OpKind::Teleport, ActionType::MoveAhead, f.x, true});
      o.push_back({OpKind::Wait, ActionType::LookDown, kInspectSteps, true});
      break;
    }
  }
  return o;
}

// Runs a script; returns true when every action succeeded (and the goal state holds).
bool run_script(Recorder& rec, const Manifestation& f, const Ops& ops, std::uint32_t seq) {
  const kitchen::Model& m = rec.m;
  kitchen::Data& d = rec.d;
  // the goal is judged before the optional inspection steps (they cannot undo it)
  const auto goal = [&] {
    if (f.kind == TaskKind::Cook) return d.cooked[f.x] != 0;
    if (f.kind == TaskKind::Fill) return d.filled[f.x] != 0;
    return true;
  };
  for (const Op& op : ops) {
    if (op.optional && !goal()) return false;  // inspect only a reached goal
    if (d.done) return op.optional;
    if (op.kind == OpKind::Teleport) {
      if (!kitchen::teleport_to(m, d, op.id)) return op.optional;
      rec.current = -1;
    } else if (op.kind == OpKind::Act) {
      int slot = kitchen::visible_slot(d, op.id);
      if (slot < 0 || kitchen::eye_distance(m, d, op.id) > kitchen::kMaxInteractDist) {
        if (!kitchen::teleport_to(m, d, op.id)) return op.optional;  // e.g. X moved into Y
        rec.current = -1;
        slot = kitchen::visible_slot(d, op.id);
      }
      if (!rec.act(kitchen::make_action(op.action, slot), seq).action_ok) return op.optional;
    } else {
      // wait with the head: LookDown/LookUp alternately, never against the pitch limit
      for (int k = 0; k < op.id && !d.done; ++k) {
        const ActionType a =
            d.agent_pitch + 1 < kitchen::kNumPitches ? ActionType::LookDown : ActionType::LookUp;
        rec.act(kitchen::make_action(a), seq);
      }
    }
  }
  return goal();
}

}  // namespace

const char* task_kind_name(TaskKind k) {
  static const char* const kNames[kNumTaskKinds] = {"pickup", "toggleon", "open", "fill",
                                                    "place",  "slice",    "cook"};
  const int i = static_cast<int>(k);
  return i >= 0 && i < kNumTaskKinds ? kNames[i] : "?";
}

Dataset build_dataset(const DatasetConfig& c) {
  if (c.patch_size != kitchen::kPatchSmall && c.patch_size != kitchen::kPatchLarge)
    throw std::invalid_argument("dataset: patch size must be 32 or 64");
  if (c.random_samples < 0) throw std::invalid_argument("dataset: --random-samples must be >= 0");
  if (c.stride < 1) throw std::invalid_argument("dataset: stride must be >= 1");
  if (c.episode_steps < 1) throw std::invalid_argument("dataset: episode steps must be >= 1");
  if (c.kitchens < 1 || c.kitchens > kitchen::kNumTasks)
    throw std::invalid_argument("dataset: kitchens must be 1..8");
  if (c.first_kitchen < 0 || c.first_kitchen + c.kitchens > kitchen::kNumTasks)
    throw std::invalid_argument("dataset: first kitchen + kitchens must be within the 8 tasks");
  kitchen::check_layout(c.layout);
  Dataset ds;
  ds.seed = c.seed;
  ds.patch_size = c.patch_size;
  ds.layout = c.layout;
  auto obs = std::make_unique<kitchen::Observation>();
  auto d = std::make_unique<kitchen::Data>();
  std::vector<std::unique_ptr<kitchen::Model>> models;
  std::vector<std::unique_ptr<kitchen::Renderer>> renderers;
  for (int i = 0; i < c.kitchens; ++i) {
    kitchen::KitchenConfig kc;
    kc.max_steps = c.episode_steps;
    kc.layout = c.layout;
    // a completed task does not end the episode: in fill-cup and cook-potato the filled cup
    // and the cooked potato *are* the task predicate, and they are only seen (and acted on)
    // when the episode goes on (docs/probe.md)
    kc.end_on_success = false;
    models.push_back(std::make_unique<kitchen::Model>(
        kitchen::build_model(static_cast<kitchen::TaskId>(c.first_kitchen + i), kc)));
    renderers.push_back(std::make_unique<kitchen::Renderer>());
    kitchen::renderer_init(*renderers.back(), *models.back());
  }

  // scripted sequences, kitchen by kitchen; names are numbered after the sort below
  std::vector<std::string> seq_names;
  if (c.scripted) {
    std::uint64_t n = 0;
    for (int i = 0; i < c.kitchens; ++i) {
      const int t = c.first_kitchen + i;  // the kitchen's TaskId
      const kitchen::Model& m = *models[i];
      Recorder rec{ds, m, *d, *renderers[i], *obs, t, Source::Scripted};
      const std::vector<Manifestation> all = enumerate(m);
      for (std::size_t j = 0; j < all.size(); j += static_cast<std::size_t>(c.stride)) {
        const Manifestation& f = all[j];
        if (c.max_sequences >= 0 && static_cast<int>(ds.sequences.size()) >= c.max_sequences) break;
        kitchen::reset(m, *d, splitmix(c.seed ^ splitmix(++n)));
        rec.current = -1;
        Sequence s{};
        s.kitchen = static_cast<std::uint8_t>(t);
        s.kind = static_cast<std::uint8_t>(f.kind);
        s.first_tuple = static_cast<std::uint32_t>(ds.tuples.size());
        const bool ok =
            run_script(rec, f, script(m, f), static_cast<std::uint32_t>(ds.sequences.size()));
        s.num_tuples = static_cast<std::uint32_t>(ds.tuples.size()) - s.first_tuple;
        s.success = ok ? 1 : 0;
        ds.sequences.push_back(s);
        seq_names.push_back(f.name);
      }
    }
  }
  std::set<std::string> unique(seq_names.begin(), seq_names.end());
  ds.task_names.assign(unique.begin(), unique.end());
  for (std::size_t i = 0; i < ds.sequences.size(); ++i)
    ds.sequences[i].task = static_cast<std::uint32_t>(
        std::lower_bound(ds.task_names.begin(), ds.task_names.end(), seq_names[i]) -
        ds.task_names.begin());

  // random play: episodes round-robin over the kitchens until enough interaction tuples
  kitchen::RandomPolicy pol = kitchen::RandomPolicy::from_seed(splitmix(c.seed ^ 0x52414E44ull));
  int samples = 0;
  for (std::uint64_t ep = 0; samples < c.random_samples; ++ep) {
    const int i = static_cast<int>(ep % static_cast<std::uint64_t>(c.kitchens));
    const kitchen::Model& m = *models[i];
    Recorder rec{ds, m, *d, *renderers[i], *obs, c.first_kitchen + i, Source::Random};
    kitchen::reset(m, *d, pol.next_episode_seed());
    while (!d->done && samples < c.random_samples) {
      const kitchen::Action a = pol.draw(*d);
      if (kitchen::is_navigation(a.type)) {
        kitchen::step(m, *d, a);
        rec.current = -1;
      } else {
        rec.act(a, kNoSequence);
        ++samples;
      }
    }
  }
  return ds;
}

DatasetCounts counts(const Dataset& ds) {
  DatasetCounts k;
  k.unique_tasks = static_cast<int>(ds.task_names.size());
  k.sequences = static_cast<int>(ds.sequences.size());
  for (const Sequence& s : ds.sequences) k.successful_sequences += s.success;
  for (const Tuple& t : ds.tuples) {
    if (t.source == static_cast<std::uint8_t>(Source::Scripted)) ++k.scripted_tuples;
    if (t.source == static_cast<std::uint8_t>(Source::Random)) ++k.random_samples;
  }
  k.frames = static_cast<int>(ds.frames.size());
  k.objects = static_cast<int>(ds.objects.size());
  return k;
}

}  // namespace agent
