#include "kitchen/observation.h"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include "arena/alloc_counter.h"
#include "kitchen/render.h"
#include "kitchen/rules.h"
#include "kitchen/step.h"
#include "kitchen/visibility.h"

namespace {

using kitchen::Data;
using kitchen::Model;
using kitchen::ObjectType;
using kitchen::Observation;
using kitchen::Renderer;

struct World {
  std::unique_ptr<Model> m;
  std::unique_ptr<Data> d = std::make_unique<Data>();
  std::unique_ptr<Renderer> r = std::make_unique<Renderer>();
  std::unique_ptr<Observation> obs = std::make_unique<Observation>();

  explicit World(kitchen::TaskId task, std::uint64_t seed = 1, int spawn = 40,
                 kitchen::Visibility vis = kitchen::Visibility::Rendered) {
    kitchen::KitchenConfig cfg;
    cfg.visibility = vis;
    m = std::make_unique<Model>(kitchen::build_model(task, cfg));
    kitchen::reset_at_spawn(*m, *d, seed, spawn);
    kitchen::renderer_init(*r, *m);
  }
  void observe(int patch = kitchen::kPatchSmall) {
    kitchen::ObserveOptions o;
    o.patch_size = patch;
    o.instance_ids = true;  // the tests compare against the per-pixel buffer
    kitchen::observe(*m, *d, *r, *obs, o);
  }
  int find(ObjectType t) const {
    for (int i = 0; i < m->num_objects; ++i)
      if (m->objects[i].type == t && d->active[i]) return i;
    return -1;
  }
  // stands the agent at cell (ix, iz) with yaw index 0..3 and pitch index 0..4
  void stand(int ix, int iz, int yaw, int pitch) {
    d->agent_ix = static_cast<std::int8_t>(ix);
    d->agent_iz = static_cast<std::int8_t>(iz);
    d->agent_yaw = static_cast<std::uint8_t>(yaw);
    d->agent_pitch = static_cast<std::uint8_t>(pitch);
  }
  // puts object id `dist` metres in front of the eye, `drop` metres below the view axis
  void place_in_view(int id, float dist, float drop = 0.0f, float side = 0.0f) {
    const kitchen::Camera c = kitchen::camera(*m, *d);
    d->pose[id].p = c.eye + c.forward * dist - c.up * drop + c.right * side;
    d->parent[id] = kitchen::kNone;
    kitchen::refresh_bounds(*m, *d, id);
  }
  // looks at fixture id from about 1 m in front of it (its front side), pitched down 30 deg
  void face(int id, float dist = 1.0f) {
    const kitchen::ObjectSpec& s = m->objects[id];
    const engine::Vec3 f = kitchen::front_direction(s);
    const engine::Vec3 p = s.pose0.p + f * (dist + (f.x != 0 ? s.half.x : s.half.z));
    const int ix = static_cast<int>(p.x / kitchen::kGridStep + kitchen::kGridHalf + 0.5f);
    const int iz = static_cast<int>(p.z / kitchen::kGridStep + kitchen::kGridHalf + 0.5f);
    // yaw index facing -f: 0 = +z, 1 = +x, 2 = -z, 3 = -x
    const int yaw = f.z < -0.5f ? 0 : f.x < -0.5f ? 1 : f.z > 0.5f ? 2 : 3;
    stand(ix, iz, yaw, kitchen::kPitchZeroIndex + (s.pose0.p.y < 1.2f ? 1 : 0));
  }
  int slot_of(int id) const {
    for (int k = 0; k < obs->num_visible; ++k)
      if (obs->ids[k] == id) return k;
    return -1;
  }
  std::vector<std::uint8_t> patch_of(int id) const {
    const int k = slot_of(id);
    if (k < 0) return {};
    return std::vector<std::uint8_t>(obs->patches[k],
                                     obs->patches[k] + obs->patch_size * obs->patch_size);
  }
};

int differing(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  int n = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) n += a[i] != b[i];
  return n;
}

TEST(Observation, BoxesAndCountsAgreeWithTheInstanceBuffer) {
  World w(kitchen::TaskId::ToastBread);
  w.face(w.m->toaster);
  w.observe();
  ASSERT_GT(w.obs->num_visible, 2);
  for (int k = 0; k < w.obs->num_visible; ++k) {
    const int v = w.obs->ids[k] + 1;
    int n = 0, x0 = 1 << 20, y0 = 1 << 20, x1 = -1, y1 = -1;
    for (int y = 0; y < kitchen::kImageSize; ++y)
      for (int x = 0; x < kitchen::kImageSize; ++x)
        if (w.r->ids[y * kitchen::kImageSize + x] == v) {
          ++n;
          x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
        }
    EXPECT_EQ(static_cast<int>(w.obs->pixels[k]), n);
    EXPECT_GT(n, 50);
    EXPECT_EQ(w.obs->box[k].x0, x0);
    EXPECT_EQ(w.obs->box[k].y0, y0);
    EXPECT_EQ(w.obs->box[k].x1, x1 + 1);
    EXPECT_EQ(w.obs->box[k].y1, y1 + 1);
    EXPECT_EQ(w.d->visible[k], w.obs->ids[k]);
  }
}

TEST(Observation, OrderIsPixelsDescendingThenIdAscending) {
  World w(kitchen::TaskId::ToastBread);
  w.face(w.m->toaster);
  w.observe();
  ASSERT_GT(w.obs->num_visible, 2);
  for (int k = 1; k < w.obs->num_visible; ++k) {
    EXPECT_GE(w.obs->pixels[k - 1], w.obs->pixels[k]);
    if (w.obs->pixels[k - 1] == w.obs->pixels[k]) {
      EXPECT_LT(w.obs->ids[k - 1], w.obs->ids[k]);
    }
  }
}

TEST(Observation, ThresholdIsMoreThanFiftyPixels) {
  World w(kitchen::TaskId::SliceBread);
  const int bread = w.find(ObjectType::Bread);
  ASSERT_GE(bread, 0);
  w.stand(9, 9, 0, kitchen::kPitchZeroIndex);  // room centre, facing North
  // slide the loaf sideways out of the view: its pixel count falls through 1..50
  int listed_at_small = -1, count_small = 0;
  for (float side = 2.0f; side > 0.0f; side -= 0.005f) {
    w.place_in_view(bread, 1.5f, 0.0f, side);
    w.observe();
    const int k = w.slot_of(bread);
    int n = 0;
    for (int i = 0; i < kitchen::kImageSize * kitchen::kImageSize; ++i)
      n += w.r->ids[i] == bread + 1;
    if (n > 0 && n <= 50) {
      EXPECT_EQ(k, -1) << n << " pixels must not be listed";
      count_small++;
    }
    if (n > 50) {
      listed_at_small = k;
      break;
    }
  }
  EXPECT_GT(count_small, 0) << "the sweep passed through 1..50 pixels";
  EXPECT_GE(listed_at_small, 0) << "more than 50 pixels is listed";
}

// Visibility::RenderedBox lists exactly the objects whose rendered pixels span a bounding box
// of more than 50 px: every object the pixel count lists, and thin or small ones it does not
// (make-salad's tomato slices, docs/task_difficulty.md).
TEST(Observation, PixelBoxModeListsByTheBoundingBoxOfTheRenderedPixels) {
  World px(kitchen::TaskId::MakeSalad);
  World box(kitchen::TaskId::MakeSalad, 1, 40, kitchen::Visibility::RenderedBox);
  int frames = 0, only_box = 0;
  for (int ix = 0; ix < kitchen::kGridCells; ++ix)
    for (int iz = 0; iz < kitchen::kGridCells; ++iz) {
      if (!box.m->walkable[ix * kitchen::kGridCells + iz]) continue;
      for (int yaw = 0; yaw < 4; ++yaw) {
        px.stand(ix, iz, yaw, kitchen::kPitchZeroIndex + 1);
        box.stand(ix, iz, yaw, kitchen::kPitchZeroIndex + 1);
        px.observe();
        box.observe();
        ++frames;
        std::vector<long> area(static_cast<std::size_t>(box.m->num_objects), 0);
        for (int id = 0; id < box.m->num_objects; ++id) {
          int x0 = kitchen::kImageSize, y0 = kitchen::kImageSize, x1 = -1, y1 = -1;
          for (int y = 0; y < kitchen::kImageSize; ++y)
            for (int x = 0; x < kitchen::kImageSize; ++x)
              if (box.r->ids[y * kitchen::kImageSize + x] == id + 1) {
                x0 = std::min(x0, x);
                y0 = std::min(y0, y);
                x1 = std::max(x1, x);
                y1 = std::max(y1, y);
              }
          if (x1 >= 0) area[static_cast<std::size_t>(id)] = long{x1 - x0 + 1} * (y1 - y0 + 1);
        }
        auto expected = [&](int id) {
          return box.m->objects[id].interactable && box.d->active[id] &&
                 area[static_cast<std::size_t>(id)] > 50;
        };
        int want = 0;
        for (int id = 0; id < box.m->num_objects; ++id) want += expected(id) ? 1 : 0;
        for (int id = 0; id < box.m->num_objects; ++id) {
          const bool listed = box.slot_of(id) >= 0;
          if (want <= kitchen::kMaxVisible) {  // past 20 the smallest drop out
            EXPECT_EQ(listed, expected(id))
                << "object " << id << " box " << area[static_cast<std::size_t>(id)] << " at " << ix
                << "," << iz << " yaw " << yaw;
          }
          if (px.slot_of(id) >= 0) {
            EXPECT_TRUE(listed) << "the pixel count lists " << id;
          }
          only_box += listed && px.slot_of(id) < 0 ? 1 : 0;
        }
      }
    }
  EXPECT_GT(frames, 100);
  EXPECT_GT(only_box, 0) << "the box rule lists some object the pixel count does not";
}

TEST(Observation, AtMostTwentyVisibleAndTheyAreTheLargest) {
  World w(kitchen::TaskId::SliceApplePotatoLettuce);
  w.stand(9, 9, 1, kitchen::kPitchZeroIndex);  // facing +x: slices show their round face
  // activate every slice slot and lay all small objects out in a grid in front of the eye
  int placed = 0;
  for (int id = 0; id < w.m->num_objects; ++id) {
    if (!w.m->objects[id].interactable) continue;
    const engine::Vec3 h = w.m->objects[id].half;
    if (h.x > 0.2f || h.y > 0.2f || h.z > 0.2f) continue;  // small objects only
    w.d->active[id] = 1;
    w.d->held[id] = 0;
    const float col = static_cast<float>(placed % 7) - 3.0f, row = static_cast<float>(placed / 7);
    w.place_in_view(id, 1.0f + 0.05f * row, 0.3f - 0.17f * row, 0.17f * col);
    ++placed;
  }
  ASSERT_GT(placed, kitchen::kMaxVisible);
  w.observe();
  EXPECT_EQ(w.obs->num_visible, kitchen::kMaxVisible);
  // every unlisted candidate has no more pixels than the smallest listed one
  const std::uint32_t last = w.obs->pixels[kitchen::kMaxVisible - 1];
  int candidates = 0;
  for (int id = 0; id < w.m->num_objects; ++id) {
    if (!w.m->objects[id].interactable || !w.d->active[id]) continue;
    std::uint32_t n = 0;
    for (int i = 0; i < kitchen::kImageSize * kitchen::kImageSize; ++i) n += w.r->ids[i] == id + 1;
    if (n > 50) ++candidates;
    if (w.slot_of(id) < 0) {
      EXPECT_LE(n, last) << "object " << id;
    }
  }
  EXPECT_GT(candidates, kitchen::kMaxVisible);
}

TEST(Observation, ObjectBehindACounterOrInsideAClosedFridgeIsNotVisible) {
  World w(kitchen::TaskId::CookPotato);
  const int potato = w.find(ObjectType::Potato);
  ASSERT_GE(potato, 0);
  const kitchen::ObjectSpec& fr = w.m->objects[w.m->fridge];
  // inside the closed fridge, on its lower shelf
  w.d->pose[potato].p = fr.pose0.p + engine::Vec3{0, -0.4f, 0};
  w.d->open[w.m->fridge] = 0;
  w.d->open_fraction[w.m->fridge] = 0;
  w.face(w.m->fridge, 0.5f);
  w.observe();
  EXPECT_LT(w.slot_of(potato), 0);
  for (int i = 0; i < kitchen::kImageSize * kitchen::kImageSize; ++i)
    ASSERT_NE(w.r->ids[i], potato + 1) << "occluded by the door";
  EXPECT_GE(w.slot_of(w.m->fridge), 0);
  // open the door: now it is seen
  w.d->open[w.m->fridge] = 1;
  w.d->open_fraction[w.m->fridge] = 1;
  w.observe();
  EXPECT_GE(w.slot_of(potato), 0);
}

TEST(Observation, SameDataGivesIdenticalBytes) {
  World a(kitchen::TaskId::MakeSalad, 3, 17), b(kitchen::TaskId::MakeSalad, 3, 17);
  a.face(a.m->dining_table);
  b.face(b.m->dining_table);
  a.observe();
  b.observe();
  EXPECT_EQ(std::memcmp(a.obs.get(), b.obs.get(), sizeof(Observation)), 0);
  EXPECT_EQ(kitchen::hash(*a.d), kitchen::hash(*b.d));
  // and a second observe of the same state reproduces it
  auto first = std::make_unique<Observation>(*a.obs);
  a.observe();
  EXPECT_EQ(std::memcmp(first.get(), a.obs.get(), sizeof(Observation)), 0);
}

TEST(Observation, SkippingTheInstanceBufferChangesNoObservationByte) {
  // the training path leaves r.ids alone; counts, boxes and patches must not depend on it
  World a(kitchen::TaskId::MakeSalad, 3, 17), b(kitchen::TaskId::MakeSalad, 3, 17);
  a.face(a.m->dining_table);
  b.face(b.m->dining_table);
  a.observe();
  kitchen::observe(*b.m, *b.d, *b.r, *b.obs, kitchen::ObserveOptions{});
  ASSERT_GT(a.obs->num_visible, 0);
  EXPECT_EQ(std::memcmp(a.obs.get(), b.obs.get(), sizeof(Observation)), 0);
}

TEST(Observation, LocIsEyePositionAndAngles) {
  World w(kitchen::TaskId::FillCup);
  w.stand(5, 12, 1, 3);
  w.observe();
  const kitchen::Camera c = kitchen::camera(*w.m, *w.d);
  EXPECT_EQ(w.obs->loc[0], c.eye.x);
  EXPECT_EQ(w.obs->loc[1], c.eye.y);
  EXPECT_EQ(w.obs->loc[2], c.eye.z);
  EXPECT_EQ(w.obs->loc[3], c.pitch);
  EXPECT_EQ(w.obs->loc[4], c.yaw);
  EXPECT_EQ(w.obs->loc[5], 0.0f);
}

TEST(Observation, OracleRowsFollowThePatchOrder) {
  World w(kitchen::TaskId::ToastBread);
  w.face(w.m->toaster);
  w.observe();
  ASSERT_GT(w.obs->num_visible, 0);
  for (int k = 0; k < w.obs->num_visible; ++k) {
    float f[kitchen::kOracleFeatures];
    kitchen::oracle_features(*w.m, *w.d, w.obs->ids[k], f);
    EXPECT_EQ(std::memcmp(f, w.obs->oracle[k], sizeof f), 0);
    EXPECT_EQ(w.obs->oracle[k][0], static_cast<float>(w.m->objects[w.obs->ids[k]].type));
    EXPECT_EQ(w.obs->oracle[k][4], 1.0f);  // visible
  }
}

TEST(Observation, LargePatchOption) {
  World w(kitchen::TaskId::ToastBread);
  w.face(w.m->toaster);
  w.observe(kitchen::kPatchLarge);
  EXPECT_EQ(w.obs->patch_size, 64);
  ASSERT_GT(w.obs->num_visible, 0);
  EXPECT_THROW(w.observe(48), std::invalid_argument);
}

TEST(Observation, HeldObjectIsDrawnAtTheHandButNotListed) {
  World w(kitchen::TaskId::CookPotato);
  const int potato = w.find(ObjectType::Potato);
  w.stand(9, 9, 0, kitchen::kPitchZeroIndex);
  w.d->held[potato] = 1;
  w.d->held_id = static_cast<std::uint16_t>(potato);
  w.d->parent[potato] = kitchen::kNone;
  w.observe();
  int n = 0;
  for (int i = 0; i < kitchen::kImageSize * kitchen::kImageSize; ++i)
    n += w.r->ids[i] == potato + 1;
  EXPECT_GT(n, 200) << "the potato in the hand is in view";
  EXPECT_LT(w.slot_of(potato), 0);
}

TEST(Observation, ZeroAllocationsAfterWarmUp) {
  World w(kitchen::TaskId::ToastBread);
  w.face(w.m->toaster);
  w.observe();
  arena::AllocGuard guard;
  for (int i = 0; i < 3; ++i) w.observe();
  w.observe(kitchen::kPatchLarge);
  EXPECT_EQ(guard.allocations(), 0u);
}

// ---- every state change changes that object's patch ----

struct StateCase {
  kitchen::TaskId task;
  ObjectType type;
  void (*set)(Data& d, int id);
};

void expect_patch_changes(World& w, int id, void (*set)(Data&, int), const char* what) {
  w.observe();
  const std::vector<std::uint8_t> before = w.patch_of(id);
  ASSERT_FALSE(before.empty()) << what << ": object not visible before";
  set(*w.d, id);
  w.observe();
  const std::vector<std::uint8_t> after = w.patch_of(id);
  ASSERT_FALSE(after.empty()) << what << ": object not visible after";
  EXPECT_GT(differing(before, after), 20) << what;
}

TEST(ObservationState, CookedPotatoIsBrowned) {
  World w(kitchen::TaskId::CookPotato);
  const int id = w.find(ObjectType::Potato);
  w.stand(9, 9, 0, kitchen::kPitchZeroIndex);
  w.place_in_view(id, 0.5f);
  expect_patch_changes(
      w, id, [](Data& d, int i) { d.cooked[i] = 1; }, "cooked");
}

TEST(ObservationState, ToastedBreadSliceIsBrowned) {
  World w(kitchen::TaskId::ToastBread);
  const int id = w.find(ObjectType::BreadSliced);
  ASSERT_GE(id, 0);
  w.stand(9, 9, 0, kitchen::kPitchZeroIndex);
  w.place_in_view(id, 0.4f);
  expect_patch_changes(
      w, id, [](Data& d, int i) { d.cooked[i] = 1; }, "toasted");
}

TEST(ObservationState, LitBurnerGlows) {
  World w(kitchen::TaskId::CookPotato);
  // a burner nothing stands on (the pot covers one of them)
  int id = -1;
  for (int i = 0; i < w.m->num_objects && id < 0; ++i) {
    if (w.m->objects[i].type != ObjectType::StoveBurner) continue;
    bool covered = false;
    for (int j = 0; j < w.m->num_objects; ++j) covered |= w.d->parent[j] == i;
    if (!covered) id = i;
  }
  ASSERT_GE(id, 0);
  w.face(id);
  w.d->agent_pitch = 4;  // look down onto the burners
  expect_patch_changes(
      w, id, [](Data& d, int i) { d.toggled[i] = 1; }, "burner on");
}

TEST(ObservationState, KnobTurnsWhenOn) {
  World w(kitchen::TaskId::CookPotato);
  const int id = w.find(ObjectType::StoveKnob);
  w.face(id, 0.25f);
  w.d->agent_pitch = 4;
  expect_patch_changes(
      w, id, [](Data& d, int i) { d.toggled[i] = 1; }, "knob on");
}

TEST(ObservationState, ToasterOnLowersLeverAndGlows) {
  World w(kitchen::TaskId::ToastBread);
  w.face(w.m->toaster);
  expect_patch_changes(
      w, w.m->toaster, [](Data& d, int i) { d.toggled[i] = 1; }, "toaster on");
}

TEST(ObservationState, FaucetOnShowsWater) {
  World w(kitchen::TaskId::FillCup);
  const int id = w.find(ObjectType::Faucet);
  w.face(id);
  expect_patch_changes(
      w, id, [](Data& d, int i) { d.toggled[i] = 1; }, "faucet on");
}

TEST(ObservationState, MicrowaveOnIsLit) {
  World w(kitchen::TaskId::CookPotato);
  if (!w.m->objects[w.m->microwave].interactable) GTEST_SKIP() << "not interactable here";
  w.face(w.m->microwave);
  expect_patch_changes(
      w, w.m->microwave, [](Data& d, int i) { d.toggled[i] = 1; }, "microwave on");
}

TEST(ObservationState, FilledCupShowsWater) {
  World w(kitchen::TaskId::FillCup);
  const int id = w.find(ObjectType::Cup);
  w.stand(9, 9, 0, 4);  // look down into the cup
  w.place_in_view(id, 0.45f);
  expect_patch_changes(
      w, id, [](Data& d, int i) { d.filled[i] = 1; }, "filled");
}

TEST(ObservationState, OpenFridgeDoorSwings) {
  World w(kitchen::TaskId::CookPotato);
  w.face(w.m->fridge);
  expect_patch_changes(
      w, w.m->fridge, [](Data& d, int i) { d.open[i] = 1, d.open_fraction[i] = 1; }, "open");
}

TEST(ObservationState, SlicedTomatoKeepsOnlyASlice) {
  World w(kitchen::TaskId::SliceLettuceTomato);
  const int id = w.find(ObjectType::Tomato);
  w.stand(9, 9, 0, kitchen::kPitchZeroIndex);
  w.place_in_view(id, 0.4f);
  expect_patch_changes(
      w, id, [](Data& d, int i) { d.sliced[i] = 1; }, "sliced");
}

TEST(ObservationState, DirtyPlateHasSpots) {
  World w(kitchen::TaskId::ApplePlateTable);
  const int id = w.find(ObjectType::Plate);
  w.stand(9, 9, 0, 4);
  w.place_in_view(id, 0.6f);
  expect_patch_changes(
      w, id, [](Data& d, int i) { d.dirty[i] = 1; }, "dirty");
}

TEST(ObservationState, BrokenEggIsCracked) {
  World w(kitchen::TaskId::CookPotato);
  const int id = w.find(ObjectType::Egg);
  if (id < 0 || !w.m->objects[id].interactable) GTEST_SKIP() << "no interactable egg here";
  w.stand(9, 9, 0, kitchen::kPitchZeroIndex);
  w.place_in_view(id, 0.3f);
  expect_patch_changes(
      w, id, [](Data& d, int i) { d.broken[i] = 1; }, "broken");
}

}  // namespace
