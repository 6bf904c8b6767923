// The kitchen layout and build_model(): furniture, task objects, walkable grid, spawns.
// Every position here is documented in docs/kitchen.md "Layout".
#include <stdexcept>
#include <string>

#include "arena/arena.h"
#include "engine/collision.h"
#include "kitchen/model.h"
#include "kitchen/tasks.h"

namespace kitchen {

namespace {

using engine::Aabb;
using engine::make_box;
using engine::Vec3;

Vec3 center(const Aabb& b) {
  return (b.lo + b.hi) * 0.5f;
}
Vec3 half_of(const Aabb& b) {
  return (b.hi - b.lo) * 0.5f;
}

struct Builder {
  Model& m;

  int add(ObjectType t, const Aabb& bounds) {
    if (m.num_objects >= kMaxObjects) arena::throw_capacity("kitchen::kMaxObjects", kMaxObjects);
    const int id = m.num_objects++;
    ObjectSpec& s = m.objects[id];
    s = ObjectSpec{};
    s.type = t;
    s.interactable = false;
    s.initially_active = true;
    s.pose0 = {center(bounds), engine::quat_identity()};
    s.half = half_of(bounds);
    s.first_slice = kNone;
    s.num_slices = 0;
    s.slice_of = kNone;
    s.link = kNone;
    return id;
  }
  // a fixture that is one box filling its bounds, with the catalog's regions scaled to it
  int add_box(ObjectType t, const Aabb& bounds) {
    const int id = add(t, bounds);
    m.objects[id].shape.push_back(make_box(m.objects[id].half, {0, 0, 0}));
    return id;
  }
  // adds a primitive given in world coordinates to object id
  void prim(int id, const Aabb& world) {
    const Vec3 c = center(world) - m.objects[id].pose0.p;
    m.objects[id].shape.push_back(make_box(half_of(world), c));
  }
  void region(int id, RegionKind k, const Aabb& world) {
    const Vec3 o = m.objects[id].pose0.p;
    m.objects[id].regions.push_back({k, world.lo - o, world.hi - o});
  }
  // a top-surface region over the object's bounds, `margin` in from the edges
  void top(int id, float margin, float headroom = 0.6f) {
    const ObjectSpec& s = m.objects[id];
    const Vec3 lo = s.pose0.p - s.half, hi = s.pose0.p + s.half;
    region(id, RegionKind::Surface,
           {{lo.x + margin, hi.y, lo.z + margin}, {hi.x - margin, hi.y + headroom, hi.z - margin}});
  }
  // a small object from the catalog, bottom centre at (x, floor_y, z)
  int add_small(ObjectType t, float x, float floor_y, float z) {
    const CatalogEntry& e = catalog(t);
    const float y = floor_y + e.half.y + kRestGap;
    const int id = add(t, {{x - e.half.x, y - e.half.y, z - e.half.z},
                           {x + e.half.x, y + e.half.y, z + e.half.z}});
    ObjectSpec& s = m.objects[id];
    s.shape = e.shape;
    s.regions = e.regions;
    s.interactable = true;
    return id;
  }
};

// world-space floor height of object id's first region
float floor_of(const Model& m, int id, int region = 0) {
  return m.objects[id].pose0.p.y + m.objects[id].regions[region].lo.y;
}

// The fixture ids (fixed in every task).
enum Fixture : int {
  kFloor = 0,
  kWallN,
  kWallS,
  kWallE,
  kWallW,
  kCounter0,
  kCounter1,
  kCounter2,
  kTable,
  kFridge,
  kMicrowave,
  kCoffee,
  kSink,
  kBasin,
  kFaucet0,
  kFaucet1,
  kStove,
  kBurner0,
  kBurner1,
  kBurner2,
  kBurner3,
  kKnob0,
  kKnob1,
  kKnob2,
  kKnob3,
  kToaster,
  kNumFixtures
};

void build_fixtures(Builder& b) {
  // floor and walls (2.5 m high, 0.1 m thick, just outside the 5 x 5 m room)
  b.add_box(ObjectType::Floor, {{-2.5f, -0.1f, -2.5f}, {2.5f, 0, 2.5f}});
  b.add_box(ObjectType::Wall, {{-2.6f, 0, 2.5f}, {2.6f, 2.5f, 2.6f}});
  b.add_box(ObjectType::Wall, {{-2.6f, 0, -2.6f}, {2.6f, 2.5f, -2.5f}});
  b.add_box(ObjectType::Wall, {{2.5f, 0, -2.5f}, {2.6f, 2.5f, 2.5f}});
  b.add_box(ObjectType::Wall, {{-2.6f, 0, -2.5f}, {-2.5f, 2.5f, 2.5f}});
  // three counter tops, 0.9 m high, 0.6 m deep
  int c = b.add_box(ObjectType::CounterTop, {{-2.5f, 0, 1.9f}, {-0.9f, 0.9f, 2.5f}});
  b.top(c, 0.03f);
  c = b.add_box(ObjectType::CounterTop, {{0.7f, 0, 1.9f}, {2.5f, 0.9f, 2.5f}});
  b.top(c, 0.03f);
  c = b.add_box(ObjectType::CounterTop, {{1.9f, 0, -1.6f}, {2.5f, 0.9f, 0.6f}});
  b.top(c, 0.03f);
  // dining table: 1.0 x 1.6 m top at 0.75 m on four legs
  const int t = b.add(ObjectType::DiningTable, {{-2.3f, 0, -0.8f}, {-1.3f, 0.75f, 0.8f}});
  b.prim(t, {{-2.3f, 0.7f, -0.8f}, {-1.3f, 0.75f, 0.8f}});
  b.prim(t, {{-2.3f, 0, -0.8f}, {-2.25f, 0.7f, -0.75f}});
  b.prim(t, {{-1.35f, 0, -0.8f}, {-1.3f, 0.7f, -0.75f}});
  b.prim(t, {{-2.3f, 0, 0.75f}, {-2.25f, 0.7f, 0.8f}});
  b.prim(t, {{-1.35f, 0, 0.75f}, {-1.3f, 0.7f, 0.8f}});
  b.top(t, 0.03f);
  // fridge against the east wall, door on its west face (the door has no collision shape)
  const int f = b.add(ObjectType::Fridge, {{1.8f, 0, 0.8f}, {2.5f, 1.8f, 1.6f}});
  b.prim(f, {{1.8f, 0, 0.8f}, {2.5f, 0.1f, 1.6f}});
  b.prim(f, {{1.8f, 1.75f, 0.8f}, {2.5f, 1.8f, 1.6f}});
  b.prim(f, {{2.45f, 0.1f, 0.8f}, {2.5f, 1.75f, 1.6f}});
  b.prim(f, {{1.8f, 0.1f, 0.8f}, {2.45f, 1.75f, 0.85f}});
  b.prim(f, {{1.8f, 0.1f, 1.55f}, {2.45f, 1.75f, 1.6f}});
  b.prim(f, {{1.8f, 0.9f, 0.85f}, {2.45f, 0.92f, 1.55f}});
  b.region(f, RegionKind::Interior, {{1.82f, 0.1f, 0.85f}, {2.45f, 0.9f, 1.55f}});
  b.region(f, RegionKind::Interior, {{1.82f, 0.92f, 0.85f}, {2.45f, 1.75f, 1.55f}});
  // microwave on the east counter, door on its west face
  const int mw = b.add(ObjectType::Microwave, {{2.0f, 0.9f, -1.5f}, {2.5f, 1.2f, -1.0f}});
  b.prim(mw, {{2.0f, 0.9f, -1.5f}, {2.5f, 0.92f, -1.0f}});
  b.prim(mw, {{2.0f, 1.18f, -1.5f}, {2.5f, 1.2f, -1.0f}});
  b.prim(mw, {{2.45f, 0.92f, -1.5f}, {2.5f, 1.18f, -1.0f}});
  b.prim(mw, {{2.0f, 0.92f, -1.5f}, {2.45f, 1.18f, -1.48f}});
  b.prim(mw, {{2.0f, 0.92f, -1.02f}, {2.45f, 1.18f, -1.0f}});
  b.region(mw, RegionKind::Interior, {{2.0f, 0.92f, -1.48f}, {2.45f, 1.18f, -1.02f}});
  // coffee machine: body at the back, a base plate where a cup stands under the spout
  const int cm = b.add(ObjectType::CoffeeMachine, {{2.1f, 0.9f, 0.15f}, {2.46f, 1.3f, 0.55f}});
  b.prim(cm, {{2.3f, 0.9f, 0.15f}, {2.46f, 1.3f, 0.55f}});
  b.prim(cm, {{2.1f, 0.9f, 0.15f}, {2.3f, 0.92f, 0.55f}});
  b.prim(cm, {{2.1f, 1.22f, 0.15f}, {2.3f, 1.3f, 0.55f}});
  b.region(cm, RegionKind::Surface, {{2.14f, 0.92f, 0.22f}, {2.26f, 1.2f, 0.48f}});
  // sink: cabinet and rim around a 0.5 x 0.4 m basin whose floor is at 0.7 m
  const int s = b.add(ObjectType::Sink, {{-0.9f, 0, 1.9f}, {-0.1f, 0.9f, 2.5f}});
  b.prim(s, {{-0.9f, 0, 1.9f}, {-0.1f, 0.7f, 2.5f}});
  b.prim(s, {{-0.9f, 0.7f, 1.9f}, {-0.1f, 0.9f, 2.0f}});
  b.prim(s, {{-0.9f, 0.7f, 2.4f}, {-0.1f, 0.9f, 2.5f}});
  b.prim(s, {{-0.9f, 0.7f, 2.0f}, {-0.75f, 0.9f, 2.4f}});
  b.prim(s, {{-0.25f, 0.7f, 2.0f}, {-0.1f, 0.9f, 2.4f}});
  // the basin: its bounds are the cavity; its shape a thin floor slab
  const int bs = b.add(ObjectType::SinkBasin, {{-0.75f, 0.68f, 2.0f}, {-0.25f, 0.9f, 2.4f}});
  b.prim(bs, {{-0.75f, 0.68f, 2.0f}, {-0.25f, 0.7f, 2.4f}});
  b.region(bs, RegionKind::Interior, {{-0.75f, 0.7f, 2.0f}, {-0.25f, 1.2f, 2.4f}});
  // two faucets on the back rim
  b.add_box(ObjectType::Faucet, {{-0.64f, 0.9f, 2.42f}, {-0.58f, 1.1f, 2.48f}});
  b.add_box(ObjectType::Faucet, {{-0.42f, 0.9f, 2.42f}, {-0.36f, 1.1f, 2.48f}});
  // stove body, 4 burners on top (front row first), 4 knobs on its front face
  b.add_box(ObjectType::Stove, {{-0.1f, 0, 1.9f}, {0.7f, 0.9f, 2.5f}});
  const float bx[4] = {0.1f, 0.5f, 0.1f, 0.5f}, bz[4] = {2.05f, 2.05f, 2.35f, 2.35f};
  for (int i = 0; i < 4; ++i) {
    const int id = b.add(ObjectType::StoveBurner,
                         {{bx[i] - 0.1f, 0.9f, bz[i] - 0.1f}, {bx[i] + 0.1f, 0.92f, bz[i] + 0.1f}});
    b.m.objects[id].shape.push_back(engine::make_cylinder(0.1f, 0.01f, {0, 0, 0}));
    b.top(id, 0.0f);
  }
  for (int i = 0; i < 4; ++i) {
    const float x = 0.0f + 0.2f * static_cast<float>(i);
    const int id =
        b.add_box(ObjectType::StoveKnob, {{x - 0.025f, 0.775f, 1.86f}, {x + 0.025f, 0.825f, 1.9f}});
    b.m.objects[id].link = static_cast<std::uint16_t>(kBurner0 + i);
    b.m.objects[kBurner0 + i].link = static_cast<std::uint16_t>(id);
  }
  // toaster on the east counter: two 6 cm slots running along z, 10 cm deep, so a
  // 12 cm bread slice pokes out of the top (visible, as in AI2-THOR)
  const int to = b.add(ObjectType::Toaster, {{2.08f, 0.9f, -0.78f}, {2.32f, 1.05f, -0.52f}});
  b.prim(to, {{2.08f, 0.9f, -0.78f}, {2.32f, 0.95f, -0.52f}});
  b.prim(to, {{2.08f, 0.95f, -0.78f}, {2.12f, 1.05f, -0.52f}});
  b.prim(to, {{2.18f, 0.95f, -0.78f}, {2.22f, 1.05f, -0.52f}});
  b.prim(to, {{2.28f, 0.95f, -0.78f}, {2.32f, 1.05f, -0.52f}});
  b.prim(to, {{2.12f, 0.95f, -0.78f}, {2.28f, 1.05f, -0.74f}});
  b.prim(to, {{2.12f, 0.95f, -0.56f}, {2.28f, 1.05f, -0.52f}});
  b.region(to, RegionKind::Interior, {{2.12f, 0.95f, -0.74f}, {2.18f, 1.3f, -0.56f}});
  b.region(to, RegionKind::Interior, {{2.22f, 0.95f, -0.74f}, {2.28f, 1.3f, -0.56f}});
  if (b.m.num_objects != kNumFixtures)
    throw std::logic_error("kitchen layout: fixture ids out of sync");
  for (int i = 0; i < kNumFixtures; ++i) {
    const CatalogEntry& e = catalog(b.m.objects[i].type);
    if (!(e.flags & kReceptacle)) b.m.objects[i].regions.clear();
  }
}

// Interactable fixture types: those of every task plus the task's own (its TaskDef row,
// from the paper's appendix "Task Details").
bool fixture_interactable(const TaskDef& task, ObjectType t) {
  using T = ObjectType;
  if (t == T::DiningTable || t == T::Microwave || t == T::CoffeeMachine || t == T::Fridge)
    return true;
  for (int k = 0; k < task.fixtures.count; ++k)
    if (task.fixtures.types[k] == t) return true;
  return false;
}

void add_slices(Builder& b, int id) {
  const CatalogEntry& e = catalog(b.m.objects[id].type);
  if (!(e.flags & kSliceable)) return;
  b.m.objects[id].first_slice = static_cast<std::uint16_t>(b.m.num_objects);
  b.m.objects[id].num_slices = e.num_slices;
  const ObjectSpec& src = b.m.objects[id];
  const CatalogEntry& se = catalog(e.slice_type);
  for (int k = 0; k < e.num_slices; ++k) {
    const Vec3 p = src.pose0.p;
    const int sid = b.add(e.slice_type, {p - se.half, p + se.half});
    ObjectSpec& s = b.m.objects[sid];
    s.shape = se.shape;
    s.initially_active = false;
    s.slice_of = static_cast<std::uint16_t>(id);
    s.interactable = b.m.objects[id].interactable;
  }
}

}  // namespace

std::string layout_error(long long layout) {
  return "layout " + std::to_string(layout) + " does not exist (this build has " +
         std::to_string(kFirstLayout) + " to " + std::to_string(kLatestLayout) + ")";
}

void check_layout(int layout) {
  if (!valid_layout(layout)) throw std::invalid_argument(layout_error(layout));
}

Model build_model(TaskId task, const KitchenConfig& cfg) {
  Model m{};
  m.task = task;
  m.cfg = cfg;
  m.dining_table = m.plate = m.sink_basin = m.toaster = m.pot = m.fridge = m.microwave = kNone;
  const TaskDef& def = task_def(task);
  check_layout(cfg.layout);
  const bool first_layout = cfg.layout == kFirstLayout;
  Builder b{m};
  build_fixtures(b);
  for (int i = 0; i < kNumFixtures; ++i)
    m.objects[i].interactable = fixture_interactable(def, m.objects[i].type);
  m.dining_table = kTable;
  m.sink_basin = kBasin;
  m.toaster = kToaster;
  m.fridge = kFridge;
  m.microwave = kMicrowave;

  // small objects of the task, at their homes (docs/kitchen.md "Object placement")
  const float counter = floor_of(m, kCounter0), table = floor_of(m, kTable);
  using T = ObjectType;
  auto place = [&](T type, float x, float floor_y, float z) {
    return b.add_small(type, x, floor_y, z);
  };
  const TaskObjects& objs = def.objects;
  int sliceable[kMaxObjects];
  int num_sliceable = 0;
  int bread_count = 0;
  for (int k = 0; k < objs.count; ++k) {
    const T type = objs.types[k];
    int id = -1;
    switch (type) {
      case T::Bread:
        if (bread_count++ == 0) {
          id = place(type, -2.0f, counter, 2.2f);
        } else if (def.layout & kLayoutPreslicedLoaf) {
          id = place(type, 2.2f, counter, -0.15f);  // the pre-sliced loaf, next to the toaster
          m.objects[id].sliced0 = true;
        } else {
          id = place(type, -1.5f, counter, 2.2f);
        }
        break;
      case T::Cup:
        id = place(type, -1.15f, counter, 2.2f);
        break;
      case T::Knife:
        // layout 2: the table's north end, 0.9-1.5 m from the bread, lettuce, tomato and
        // potato (layout 1: the NE counter, 2.5-3.6 m from all of them)
        id = first_layout ? place(type, 1.0f, counter, 2.1f) : place(type, -1.9f, table, 0.7f);
        break;
      case T::Spatula:
        id = place(type, 1.45f, counter, 2.1f);
        break;
      case T::Plate:
        if (def.layout & kLayoutSaladTable)
          id = place(type, -1.85f, table, 0.35f);
        else if ((def.layout & kLayoutAppleOnCounter) && !first_layout)
          id = place(type, -1.55f, counter, 2.2f);  // apple-plate-table: 1.3 m from the table
        else
          id = place(type, 2.1f, counter, 2.15f);
        m.plate = static_cast<std::uint16_t>(id);
        break;
      case T::Apple:
        if (!(def.layout & kLayoutAppleOnCounter))
          id = place(type, -1.6f, table, 0.45f);
        else
          id = first_layout ? place(type, 1.75f, counter, 2.15f)
                            : place(type, -1.3f, counter, 2.05f);  // beside the plate
        break;
      case T::Egg:
        id = place(type, 2.1f, floor_of(m, kFridge), 1.2f);
        break;
      case T::Pot:
        id = place(type, 0.1f, floor_of(m, kBurner0), 2.05f);
        m.pot = static_cast<std::uint16_t>(id);
        break;
      case T::Pan:
        id = place(type, 0.5f, floor_of(m, kBurner3), 2.35f);
        m.objects[id].dirty0 = true;  // one dirty object per kitchen, for the faucet rule
        break;
      case T::Tomato:
        id = place(type, -1.6f, table, -0.15f);
        m.objects[id].sliced0 = (def.layout & kLayoutSaladTable) != 0;
        break;
      case T::Lettuce:
        id = place(type, -1.6f, table, -0.45f);
        m.objects[id].sliced0 = (def.layout & kLayoutSaladTable) != 0;
        break;
      case T::Potato:
        id = place(type, -1.6f, table, 0.15f);
        break;
      default:
        throw std::logic_error("kitchen layout: no home for a task object type");
    }
    // layout 1 collided the round sliceable objects as spheres, whose slices could overlap
    // a neighbour (docs/kitchen.md "Physics"); kept so its runs replay as they ran
    if (first_layout && (type == T::Tomato || type == T::Lettuce || type == T::Apple)) {
      m.objects[id].shape.clear();
      m.objects[id].shape.push_back(engine::make_sphere(catalog(type).half.x, {0, 0, 0}));
    }
    if (catalog(type).flags & kSliceable) sliceable[num_sliceable++] = id;
  }
  // slice slots after all small objects, in the order of their sources
  for (int k = 0; k < num_sliceable; ++k) add_slices(b, sliceable[k]);

  // walkable grid: the agent cylinder against every static fixture (FCL, at build time)
  engine::Compound agent;
  agent.push_back(engine::make_cylinder(kAgentRadius, kAgentHeight / 2, {0, 0, 0}));
  for (int ix = 0; ix < kGridCells; ++ix)
    for (int iz = 0; iz < kGridCells; ++iz) {
      const engine::Pose p{{cell_coord(ix), 0.01f + kAgentHeight / 2, cell_coord(iz)},
                           engine::quat_identity()};
      bool free = true;
      for (int i = 0; i < kNumFixtures && free; ++i) {
        const ObjectSpec& s = m.objects[i];
        free = !engine::overlap(agent, p, s.shape, s.pose0);
      }
      m.walkable[cell_index(ix, iz)] = free;
    }
  // the 81 spawns: the central 9 x 9 block of cells (x, z in [-1, 1] m), row-major in x
  int n = 0;
  for (int ix = kGridHalf - 4; ix <= kGridHalf + 4; ++ix)
    for (int iz = kGridHalf - 4; iz <= kGridHalf + 4; ++iz) {
      if (!m.walkable[cell_index(ix, iz)])
        throw std::logic_error("kitchen layout: a spawn cell is blocked");
      m.spawn_cells[n++] = static_cast<std::uint16_t>(cell_index(ix, iz));
    }
  // occluders: box primitives of furniture big enough to hide things (not floor/walls/knobs)
  for (int i = 0; i < kNumFixtures; ++i) {
    const ObjectType ty = m.objects[i].type;
    if (ty == T::Floor || ty == T::Wall || ty == T::StoveKnob || ty == T::Faucet ||
        ty == T::StoveBurner || ty == T::SinkBasin)
      continue;
    for (const engine::Primitive& p : m.objects[i].shape) {
      if (p.kind != engine::ShapeKind::Box) continue;
      m.occluders[m.num_occluders] = engine::world_aabb(p, m.objects[i].pose0);
      m.occluder_owner[m.num_occluders++] = static_cast<std::uint16_t>(i);
    }
  }
  return m;
}

}  // namespace kitchen
