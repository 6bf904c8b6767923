// The object catalog: affordances, masses and default shapes (metres, y up).
#include "kitchen/catalog.h"

#include <cstring>

namespace kitchen {

namespace {

using engine::make_box;
using engine::make_cylinder;
using engine::make_sphere;
using engine::Vec3;

struct Table {
  CatalogEntry e[kNumObjectTypes];
};

CatalogEntry entry(const char* name, std::uint16_t flags, float mass, Vec3 half) {
  CatalogEntry c{};
  c.name = name;
  c.flags = flags;
  c.mass = mass;
  c.half = half;
  c.slice_type = ObjectType::Floor;
  c.num_slices = 0;
  return c;
}
void box(CatalogEntry& c) {
  c.shape.push_back(make_box(c.half, {0, 0, 0}));
}
void surface(CatalogEntry& c, float margin) {
  // a support region over the whole top face, `margin` in from the edges
  c.regions.push_back({RegionKind::Surface,
                       {-c.half.x + margin, c.half.y, -c.half.z + margin},
                       {c.half.x - margin, c.half.y + 0.5f, c.half.z - margin}});
}
// An open-topped container: a floor slab and four walls of thickness t, interior region.
void tub(CatalogEntry& c, float t) {
  const Vec3 h = c.half;
  c.shape.push_back(make_box({h.x, t / 2, h.z}, {0, -h.y + t / 2, 0}));
  c.shape.push_back(make_box({t / 2, h.y, h.z}, {-h.x + t / 2, 0, 0}));
  c.shape.push_back(make_box({t / 2, h.y, h.z}, {h.x - t / 2, 0, 0}));
  c.shape.push_back(make_box({h.x - t, h.y, t / 2}, {0, 0, -h.z + t / 2}));
  c.shape.push_back(make_box({h.x - t, h.y, t / 2}, {0, 0, h.z - t / 2}));
  c.regions.push_back(
      {RegionKind::Interior, {-h.x + t, -h.y + t, -h.z + t}, {h.x - t, h.y, h.z - t}});
}

Table build() {
  Table t{};
  auto at = [&](ObjectType ty) -> CatalogEntry& { return t.e[static_cast<int>(ty)]; };
  const std::uint16_t S = kStatic, P = kPickupable, R = kReceptacle;

  // furniture: default sizes; the layout (kitchen/layout.cc) sizes each instance
  at(ObjectType::Floor) = entry("Floor", S, 0, {2.5f, 0.05f, 2.5f});
  box(at(ObjectType::Floor));
  at(ObjectType::Wall) = entry("Wall", S, 0, {2.6f, 1.25f, 0.05f});
  box(at(ObjectType::Wall));
  at(ObjectType::CounterTop) = entry("CounterTop", S | R, 0, {0.8f, 0.45f, 0.3f});
  box(at(ObjectType::CounterTop));
  surface(at(ObjectType::CounterTop), 0.03f);
  at(ObjectType::DiningTable) = entry("DiningTable", S | R, 0, {0.5f, 0.375f, 0.8f});
  at(ObjectType::Fridge) = entry("Fridge", S | R | kOpenable, 0, {0.35f, 0.9f, 0.4f});
  at(ObjectType::Microwave) =
      entry("Microwave", S | R | kOpenable | kToggleable, 0, {0.25f, 0.15f, 0.25f});
  at(ObjectType::CoffeeMachine) =
      entry("CoffeeMachine", S | R | kToggleable, 0, {0.18f, 0.2f, 0.2f});
  at(ObjectType::Sink) = entry("Sink", S, 0, {0.4f, 0.45f, 0.3f});
  at(ObjectType::SinkBasin) = entry("SinkBasin", S | R, 0, {0.25f, 0.1f, 0.2f});
  at(ObjectType::Faucet) = entry("Faucet", S | kToggleable, 0, {0.03f, 0.1f, 0.03f});
  box(at(ObjectType::Faucet));
  at(ObjectType::Stove) = entry("Stove", S, 0, {0.4f, 0.45f, 0.3f});
  box(at(ObjectType::Stove));
  at(ObjectType::StoveBurner) = entry("StoveBurner", S | R, 0, {0.1f, 0.01f, 0.1f});
  at(ObjectType::StoveBurner).shape.push_back(make_cylinder(0.1f, 0.01f, {0, 0, 0}));
  surface(at(ObjectType::StoveBurner), 0.0f);
  at(ObjectType::StoveKnob) = entry("StoveKnob", S | kToggleable, 0, {0.025f, 0.025f, 0.02f});
  box(at(ObjectType::StoveKnob));
  at(ObjectType::Toaster) = entry("Toaster", S | R | kToggleable, 0, {0.12f, 0.1f, 0.13f});

  // small objects
  at(ObjectType::Bread) = entry("Bread", P | kSliceable, 0.5f, {0.15f, 0.06f, 0.07f});
  box(at(ObjectType::Bread));
  at(ObjectType::Bread).slice_type = ObjectType::BreadSliced;
  at(ObjectType::Bread).num_slices = 5;  // the paper: 5 bread slices
  at(ObjectType::BreadSliced) = entry("BreadSliced", P | kCookable, 0.05f, {0.025f, 0.06f, 0.07f});
  box(at(ObjectType::BreadSliced));
  at(ObjectType::Egg) = entry("Egg", P | kBreakable | kCookable, 0.06f, {0.03f, 0.03f, 0.03f});
  at(ObjectType::Egg).shape.push_back(make_sphere(0.03f, {0, 0, 0}));
  at(ObjectType::Cup) = entry("Cup", P | kFillable | kDirtyable, 0.2f, {0.04f, 0.05f, 0.04f});
  at(ObjectType::Cup).shape.push_back(make_cylinder(0.04f, 0.05f, {0, 0, 0}));
  at(ObjectType::Pot) = entry("Pot", P | R | kFillable | kDirtyable, 1.0f, {0.12f, 0.07f, 0.12f});
  tub(at(ObjectType::Pot), 0.01f);
  at(ObjectType::Pan) = entry("Pan", P | R | kDirtyable, 0.8f, {0.12f, 0.03f, 0.12f});
  tub(at(ObjectType::Pan), 0.01f);
  at(ObjectType::Tomato) = entry("Tomato", P | kSliceable, 0.1f, {0.04f, 0.04f, 0.04f});
  box(at(ObjectType::Tomato));  // round, but collides as the box its slices fill
  at(ObjectType::Tomato).slice_type = ObjectType::TomatoSliced;
  at(ObjectType::Tomato).num_slices = 7;  // the paper: 7 tomato slices
  at(ObjectType::TomatoSliced) = entry("TomatoSliced", P, 0.012f, {0.005f, 0.04f, 0.04f});
  box(at(ObjectType::TomatoSliced));
  at(ObjectType::Knife) = entry("Knife", P, 0.1f, {0.12f, 0.01f, 0.015f});
  box(at(ObjectType::Knife));
  at(ObjectType::Lettuce) = entry("Lettuce", P | kSliceable, 0.3f, {0.08f, 0.08f, 0.08f});
  box(at(ObjectType::Lettuce));  // round, but collides as the box its slices fill
  at(ObjectType::Lettuce).slice_type = ObjectType::LettuceSliced;
  at(ObjectType::Lettuce).num_slices = 7;  // the paper: 7 lettuce slices
  at(ObjectType::LettuceSliced) = entry("LettuceSliced", P, 0.03f, {0.01f, 0.08f, 0.08f});
  box(at(ObjectType::LettuceSliced));
  at(ObjectType::Apple) = entry("Apple", P | kSliceable, 0.15f, {0.04f, 0.04f, 0.04f});
  box(at(ObjectType::Apple));  // round, but collides as the box its slices fill
  at(ObjectType::Apple).slice_type = ObjectType::AppleSliced;
  at(ObjectType::Apple).num_slices = 4;  // our choice (the paper gives no count)
  at(ObjectType::AppleSliced) = entry("AppleSliced", P, 0.03f, {0.008f, 0.04f, 0.04f});
  box(at(ObjectType::AppleSliced));
  at(ObjectType::Potato) =
      entry("Potato", P | kSliceable | kCookable, 0.2f, {0.06f, 0.035f, 0.04f});
  box(at(ObjectType::Potato));
  at(ObjectType::Potato).slice_type = ObjectType::PotatoSliced;
  at(ObjectType::Potato).num_slices = 4;  // our choice (the paper gives no count)
  at(ObjectType::PotatoSliced) =
      entry("PotatoSliced", P | kCookable, 0.04f, {0.012f, 0.035f, 0.04f});
  box(at(ObjectType::PotatoSliced));
  at(ObjectType::Spatula) = entry("Spatula", P, 0.1f, {0.13f, 0.01f, 0.03f});
  box(at(ObjectType::Spatula));
  at(ObjectType::Plate) = entry("Plate", P | R | kDirtyable, 0.4f, {0.11f, 0.01f, 0.11f});
  at(ObjectType::Plate).shape.push_back(make_cylinder(0.11f, 0.01f, {0, 0, 0}));
  surface(at(ObjectType::Plate), 0.03f);
  return t;
}

const Table& table() {
  static const Table t = build();
  return t;
}

}  // namespace

const CatalogEntry& catalog(ObjectType t) {
  return table().e[static_cast<int>(t)];
}

const char* type_name(ObjectType t) {
  static const char* const kNames[] = {
#define LK_X(name) #name,
      LK_OBJECT_TYPES(LK_X)
#undef LK_X
  };
  const int i = static_cast<int>(t);
  return i < kNumObjectTypes ? kNames[i] : "?";
}

bool parse_type(const char* name, ObjectType* out) {
  for (int i = 0; i < kNumObjectTypes; ++i)
    if (std::strcmp(name, type_name(static_cast<ObjectType>(i))) == 0) {
      *out = static_cast<ObjectType>(i);
      return true;
    }
  return false;
}

}  // namespace kitchen
