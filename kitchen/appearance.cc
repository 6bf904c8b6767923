#include "kitchen/appearance.h"

namespace kitchen {
namespace {

using engine::Material;
using engine::Texture;

struct Rgb {
  std::uint8_t r, g, b;
};

Material plain(Rgb c) {
  return {{c.r, c.g, c.b}, {c.r, c.g, c.b}, Texture::kNone, 0, 0};
}
Material pattern(Rgb a, Rgb b, Texture t, float freq) {
  return {{a.r, a.g, a.b}, {b.r, b.g, b.b}, t, 0, freq};
}
Material glow(Rgb c) {
  Material m = plain(c);
  m.emissive = 1;
  return m;
}

// mixes colour c towards t by k/256 (integer, exact)
void mix(std::uint8_t* c, Rgb t, int k) {
  const std::uint8_t tt[3] = {t.r, t.g, t.b};
  for (int i = 0; i < 3; ++i) c[i] = static_cast<std::uint8_t>((c[i] * (256 - k) + tt[i] * k) >> 8);
}

constexpr Rgb kOff{40, 40, 42};      // unlit element / dark slot
constexpr Rgb kWater{70, 140, 230};  // water surface and stream
constexpr Rgb kBrown{105, 55, 20};   // what cooking turns food into
constexpr Rgb kDirt{95, 80, 45};     // dirt spots

// Base colours per type, before state.
void base_palette(ObjectType t, Material p[kMaterialsPerObject]) {
  for (int i = 0; i < kMaterialsPerObject; ++i) p[i] = plain({128, 128, 128});
  p[2] = plain({35, 35, 38});
  p[3] = plain(kOff);
  switch (t) {
    case ObjectType::Floor:
      p[0] = plain({170, 150, 120});  // tiles (geometry, kitchen/mesh.cc)
      p[1] = plain({135, 115, 90});
      break;
    case ObjectType::Wall:
      p[0] = plain({215, 210, 195});
      break;
    case ObjectType::CounterTop:
      p[0] = plain({150, 100, 60});   // wood cabinet
      p[1] = plain({200, 200, 195});  // stone top
      p[2] = plain({120, 78, 45});
      break;
    case ObjectType::Sink:
      p[0] = plain({150, 100, 60});
      p[2] = plain({120, 78, 45});
      break;
    case ObjectType::DiningTable:
      p[0] = plain({120, 75, 40});
      break;
    case ObjectType::Fridge:
      p[0] = plain({225, 228, 232});                                              // door
      p[1] = pattern({235, 238, 240}, {190, 200, 210}, Texture::kStripes, 6.0f);  // shelves
      p[2] = plain({90, 90, 95});
      break;
    case ObjectType::Microwave:
      p[0] = plain({60, 60, 65});
      p[1] = plain({170, 170, 175});
      p[2] = plain({20, 20, 22});
      p[3] = plain({70, 70, 60});
      break;
    case ObjectType::CoffeeMachine:
      p[0] = plain({50, 50, 55});
      p[3] = plain({90, 20, 20});
      break;
    case ObjectType::SinkBasin:
      p[0] = plain({175, 180, 185});
      break;
    case ObjectType::Faucet:
      p[0] = plain({200, 200, 210});
      p[3] = glow(kWater);
      break;
    case ObjectType::Stove:
      p[0] = plain({225, 225, 225});
      p[1] = plain({160, 160, 165});
      p[2] = plain({30, 30, 32});
      break;
    case ObjectType::StoveBurner:
      p[0] = plain({55, 55, 58});
      break;
    case ObjectType::StoveKnob:
      p[0] = plain({25, 25, 25});
      p[1] = plain({240, 240, 240});
      p[3] = glow({255, 140, 30});
      break;
    case ObjectType::Toaster:
      p[0] = plain({185, 185, 195});
      break;
    case ObjectType::Bread:
    case ObjectType::BreadSliced:
      p[0] = plain({185, 120, 55});   // crust
      p[1] = plain({240, 220, 170});  // crumb
      break;
    case ObjectType::Egg:
      p[0] = plain({240, 225, 200});
      p[1] = plain({250, 250, 245});
      p[3] = plain({250, 190, 20});
      break;
    case ObjectType::Cup:
      p[0] = plain({90, 160, 200});
      p[3] = plain(kWater);
      break;
    case ObjectType::Plate:
      p[0] = plain({245, 245, 240});
      p[1] = plain({230, 230, 225});
      break;
    case ObjectType::Pot:
      p[0] = plain({110, 110, 120});
      p[3] = plain(kWater);
      break;
    case ObjectType::Pan:
      p[0] = plain({45, 45, 50});
      p[3] = plain(kWater);
      break;
    case ObjectType::Tomato:
      p[0] = plain({215, 35, 30});
      p[1] = plain({40, 130, 40});
      break;
    case ObjectType::TomatoSliced:
      p[0] = pattern({235, 80, 60}, {250, 210, 120}, Texture::kSpots, 120.0f);  // seeds
      p[1] = plain({215, 35, 30});
      break;
    case ObjectType::Knife:
      p[0] = plain({205, 210, 220});
      p[1] = plain({30, 25, 20});
      break;
    case ObjectType::Lettuce:
      p[0] = pattern({90, 170, 60}, {150, 210, 100}, Texture::kStripes, 60.0f);
      p[1] = plain({130, 200, 90});
      break;
    case ObjectType::LettuceSliced:
      p[0] = pattern({190, 230, 150}, {120, 190, 80}, Texture::kStripes, 150.0f);
      p[1] = plain({90, 170, 60});
      break;
    case ObjectType::Apple:
      p[0] = plain({190, 30, 40});
      p[1] = plain({60, 150, 40});
      p[2] = plain({80, 50, 20});
      break;
    case ObjectType::AppleSliced:
      p[0] = plain({245, 235, 190});
      p[1] = plain({190, 30, 40});
      break;
    case ObjectType::Potato:
      p[0] = pattern({165, 125, 75}, {120, 85, 45}, Texture::kSpots, 90.0f);  // eyes
      break;
    case ObjectType::PotatoSliced:
      p[0] = plain({240, 225, 150});
      p[1] = plain({165, 125, 75});
      break;
    case ObjectType::Spatula:
      p[0] = plain({230, 120, 40});
      p[1] = plain({40, 40, 40});
      break;
  }
}

}  // namespace

void object_palette(const Model& m, const Data& d, int id, Material p[kMaterialsPerObject]) {
  const ObjectType t = m.objects[id].type;
  base_palette(t, p);
  if (d.cooked[id]) {
    // browned (toasted bread turns the crumb brown, a cooked potato darkens all over)
    for (int i = 0; i < 2; ++i) {
      mix(p[i].color, kBrown, 150);
      mix(p[i].color2, kBrown, 150);
    }
    if (t == ObjectType::Egg) p[0] = plain({250, 250, 245}), p[3] = plain({240, 170, 10});
  }
  if (d.dirty[id]) {
    // spots over the main surface; the clean colour stays between them
    p[0].texture = Texture::kSpots;
    p[0].frequency = 45.0f;
    p[0].color2[0] = kDirt.r, p[0].color2[1] = kDirt.g, p[0].color2[2] = kDirt.b;
    p[1] = p[0];
  }
  if (d.toggled[id]) {
    switch (t) {
      case ObjectType::StoveBurner:
        p[3] = pattern({255, 90, 20}, {255, 170, 40}, Texture::kStripes, 80.0f);
        p[3].emissive = 1;
        break;
      case ObjectType::Toaster:
        p[3] = glow({255, 120, 30});
        break;
      case ObjectType::Microwave:
        p[3] = glow({255, 230, 140});
        p[1] = glow({230, 220, 170});
        break;
      case ObjectType::CoffeeMachine:
        p[3] = glow({40, 255, 60});
        break;
      default:
        break;
    }
  }
  if (d.temperature[id] == 1 && t == ObjectType::Pot) mix(p[0].color, {160, 60, 40}, 60);
}

}  // namespace kitchen
