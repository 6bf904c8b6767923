// The object catalog: every object type, its affordances, mass and default geometry.
//
//   const kitchen::CatalogEntry& e = kitchen::catalog(kitchen::ObjectType::Pot);
//   if (e.flags & kitchen::kReceptacle) ...      // e.shape, e.regions in the object frame
//   const char* n = kitchen::type_name(kitchen::ObjectType::Pot);   // "Pot"
//
// One X-macro list (LK_OBJECT_TYPES) defines the enum, the names and the catalog order.
// Units are metres, y is up, objects are never tilted. Furniture instances take their
// actual size from the layout (kitchen::Model::objects[i].shape): the catalog holds the
// default size and what every instance of the type can do. Sliceable types list the type
// of their slices and how many one object yields (see docs/kitchen.md "Slicing").
#pragma once

#include <cstdint>

#include "arena/fixed_vector.h"
#include "engine/math.h"
#include "engine/shape.h"

namespace kitchen {

// clang-format off
#define LK_OBJECT_TYPES(X)                                                              \
  /* furniture and fixtures */                                                          \
  X(Floor) X(Wall) X(CounterTop) X(DiningTable) X(Fridge) X(Microwave) X(CoffeeMachine) \
  X(Sink) X(SinkBasin) X(Faucet) X(Stove) X(StoveBurner) X(StoveKnob) X(Toaster)        \
  /* small objects */                                                                   \
  X(Bread) X(BreadSliced) X(Egg) X(Cup) X(Pot) X(Pan) X(Tomato) X(TomatoSliced)         \
  X(Knife) X(Lettuce) X(LettuceSliced) X(Apple) X(AppleSliced) X(Potato)                \
  X(PotatoSliced) X(Spatula) X(Plate)
// clang-format on

enum class ObjectType : std::uint8_t {
#define LK_X(name) name,
  LK_OBJECT_TYPES(LK_X)
#undef LK_X
};
#define LK_X(name) +1
inline constexpr int kNumObjectTypes = 0 LK_OBJECT_TYPES(LK_X);
#undef LK_X

// Affordance flags (CatalogEntry::flags).
enum : std::uint16_t {
  kPickupable = 1u << 0,
  kReceptacle = 1u << 1,  // has support/interior regions other objects can rest in/on
  kOpenable = 1u << 2,
  kToggleable = 1u << 3,
  kSliceable = 1u << 4,
  kFillable = 1u << 5,
  kCookable = 1u << 6,
  kBreakable = 1u << 7,
  kDirtyable = 1u << 8,
  kStatic = 1u << 9,  // never moves (furniture): part of the precomputed walkable grid
};

// A place where objects rest, as a box in the receptacle's frame. An object is on/in the
// receptacle when the centre of its bottom face lies within [lo.x, hi.x] x [lo.z, hi.z],
// at most kRestTolerance above lo.y; for an Interior region its whole footprint and height
// must also lie inside the box. Support regions are surfaces (hi.y - lo.y is the headroom).
enum class RegionKind : std::uint8_t { Surface = 0, Interior = 1 };
struct Region {
  RegionKind kind;
  engine::Vec3 lo, hi;
};
// Regions per receptacle: the fridge has 2 shelves; past it push_back throws.
inline constexpr int kMaxRegions = 4;
using Regions = arena::FixedVector<Region, kMaxRegions>;
// How far above a support floor an object's bottom may be and still rest on it (m):
// Put leaves objects 0.5 mm above the floor, so 5 mm covers float slack with margin.
inline constexpr float kRestTolerance = 0.005f;
// Gap Put leaves between a resting object's bottom and its support floor (m): keeps resting
// contact out of the FCL overlap tests.
inline constexpr float kRestGap = 0.0005f;

struct CatalogEntry {
  const char* name;
  std::uint16_t flags;
  float mass;               // kg
  engine::Compound shape;   // default collision shape, object frame (origin = bounds centre)
  engine::Vec3 half;        // default half extents of the bounds
  Regions regions;          // receptacles only
  ObjectType slice_type;    // sliceable only: the type of the slices
  std::uint8_t num_slices;  // sliceable only: slices one object yields
};

const CatalogEntry& catalog(ObjectType t);
const char* type_name(ObjectType t);
// Parses a type name ("Pot"); returns false for unknown names.
bool parse_type(const char* name, ObjectType* out);

}  // namespace kitchen
