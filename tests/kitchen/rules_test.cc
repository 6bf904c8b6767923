// kitchen/rules: every state rule (heat, cook, chill, warm back, clean, fill, slice, break)
// and every placement rule (closed receptacles, room, carried contents), through step().
#include "kitchen/rules.h"

#include <gtest/gtest.h>

#include "kitchen/step.h"
#include "kitchen/visibility.h"
#include "kitchen_test_util.h"

namespace kitchen {
namespace {

using namespace kitchen::testing;
using T = ObjectType;

struct Kitchen {
  explicit Kitchen(TaskId t, int spawn = 40) : m(build_model(t, {})) {
    reset_at_spawn(m, d, 1, spawn);
  }
  Model m;
  Data d;
};

TEST(Heat, PotatoInPotOnLitBurnerCooksOnTheFifthHeatedStep) {
  Kitchen k(TaskId::CookPotato);
  const int potato = find_type(k.m, k.d, T::Potato);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Pickup, potato).action_ok);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Put, k.m.pot).action_ok);
  EXPECT_EQ(k.d.parent[potato], k.m.pot);
  const int burner = k.d.parent[k.m.pot];
  ASSERT_EQ(k.d.type[burner], T::StoveBurner);
  const int knob = k.m.objects[burner].link;
  ASSERT_TRUE(act(k.m, k.d, ActionType::ToggleOn, knob).action_ok);
  EXPECT_TRUE(k.d.toggled[burner]);
  EXPECT_EQ(k.d.heat_steps[potato], 1);  // the toggle step already heats (rules run after it)
  EXPECT_EQ(k.d.temperature[potato], 1);
  for (int s = 2; s < kCookSteps; ++s) {
    wait(k.m, k.d);
    EXPECT_FALSE(k.d.cooked[potato]) << "heated steps " << s;
  }
  const StepResult r = wait(k.m, k.d);
  EXPECT_TRUE(k.d.cooked[potato]);
  EXPECT_TRUE(r.success);
  EXPECT_TRUE(r.done);
  EXPECT_FLOAT_EQ(r.reward, 1.0f - 0.04f);
}

TEST(Heat, UnlitBurnerDoesNotHeatAndEachKnobLightsOnlyItsBurner) {
  Kitchen k(TaskId::CookPotato);
  const int potato = find_type(k.m, k.d, T::Potato);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Pickup, potato).action_ok);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Put, k.m.pot).action_ok);
  const int pot_burner = k.d.parent[k.m.pot];
  // light a different burner
  int other_knob = -1;
  for (int i = 0; i < k.m.num_objects; ++i)
    if (k.d.type[i] == T::StoveKnob && k.m.objects[i].link != pot_burner) other_knob = i;
  ASSERT_TRUE(act(k.m, k.d, ActionType::ToggleOn, other_knob).action_ok);
  EXPECT_TRUE(k.d.toggled[k.m.objects[other_knob].link]);
  EXPECT_FALSE(k.d.toggled[pot_burner]);
  for (int s = 0; s < 3 * kCookSteps; ++s) wait(k.m, k.d);
  EXPECT_FALSE(k.d.cooked[potato]);
  EXPECT_EQ(k.d.temperature[potato], 0);
  EXPECT_EQ(act(k.m, k.d, ActionType::ToggleOn, other_knob).failure, Failure::AlreadyOn);
  EXPECT_TRUE(act(k.m, k.d, ActionType::ToggleOff, other_knob).action_ok);
  EXPECT_FALSE(k.d.toggled[k.m.objects[other_knob].link]);
  EXPECT_EQ(act(k.m, k.d, ActionType::ToggleOff, other_knob).failure, Failure::AlreadyOff);
}

TEST(Heat, HotObjectsReturnToRoomTempAndCarriedContentsStopHeating) {
  Kitchen k(TaskId::CookPotato);
  const int potato = find_type(k.m, k.d, T::Potato);
  act(k.m, k.d, ActionType::Pickup, potato);
  act(k.m, k.d, ActionType::Put, k.m.pot);
  const int knob = k.m.objects[k.d.parent[k.m.pot]].link;
  act(k.m, k.d, ActionType::ToggleOn, knob);
  EXPECT_EQ(k.d.temperature[potato], 1);
  // pick the pot up: the potato rides along (same displacement) and leaves the heat
  const engine::Vec3 pot0 = k.d.pose[k.m.pot].p, potato0 = k.d.pose[potato].p;
  ASSERT_TRUE(act(k.m, k.d, ActionType::Pickup, k.m.pot).action_ok);
  const engine::Vec3 dpot = k.d.pose[k.m.pot].p - pot0, dpotato = k.d.pose[potato].p - potato0;
  EXPECT_NEAR(dpot.x, dpotato.x, 1e-5f);
  EXPECT_NEAR(dpot.y, dpotato.y, 1e-5f);
  EXPECT_NEAR(dpot.z, dpotato.z, 1e-5f);
  EXPECT_EQ(k.d.parent[potato], k.m.pot);
  const int heat = k.d.heat_steps[potato];
  EXPECT_LT(heat, kCookSteps);
  // the pickup step was the first step without heat
  for (int s = 2; s < kRoomSteps; ++s) {
    wait(k.m, k.d);
    ASSERT_EQ(k.d.temperature[potato], 1) << s;
  }
  wait(k.m, k.d);
  EXPECT_EQ(k.d.temperature[potato], 0);
  EXPECT_EQ(k.d.heat_steps[potato], heat);
  EXPECT_FALSE(k.d.cooked[potato]);
}

TEST(Cold, ObjectsInAClosedFridgeTurnColdAfterFiveSteps) {
  Kitchen k(TaskId::SliceBread);
  const int egg = find_type(k.m, k.d, T::Egg);
  EXPECT_EQ(k.d.parent[egg], k.m.fridge);
  for (int s = 1; s < kChillSteps; ++s) wait(k.m, k.d);
  EXPECT_EQ(k.d.temperature[egg], 0);
  wait(k.m, k.d);
  EXPECT_EQ(k.d.temperature[egg], 2);
  // an open fridge does not chill: cold_steps restart after opening
  ASSERT_TRUE(act(k.m, k.d, ActionType::Open, k.m.fridge).action_ok);
  EXPECT_EQ(k.d.cold_steps[egg], 0);
}

TEST(Receptacles, ClosedFridgeBlocksPutAndPickupUntilOpened) {
  Kitchen k(TaskId::ApplePlateTable);
  const int apple = find_type(k.m, k.d, T::Apple);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Pickup, apple).action_ok);
  EXPECT_EQ(act(k.m, k.d, ActionType::Put, k.m.fridge).failure, Failure::ReceptacleClosed);
  EXPECT_EQ(k.d.held_id, apple);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Open, k.m.fridge).action_ok);
  EXPECT_EQ(act(k.m, k.d, ActionType::Open, k.m.fridge).failure, Failure::AlreadyOpen);
  EXPECT_FLOAT_EQ(k.d.open_fraction[k.m.fridge], 1.0f);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Put, k.m.fridge).action_ok);
  EXPECT_EQ(k.d.parent[apple], k.m.fridge);
  EXPECT_EQ(k.d.held_id, kNone);
  ASSERT_TRUE(go_to(k.m, k.d, apple));  // stand where the apple is within reach
  ASSERT_TRUE(act(k.m, k.d, ActionType::Close, k.m.fridge).action_ok);
  EXPECT_EQ(act(k.m, k.d, ActionType::Close, k.m.fridge).failure, Failure::AlreadyClosed);
  ASSERT_LE(eye_distance(k.m, k.d, apple), kMaxInteractDist);
  EXPECT_TRUE(inside_closed(k.m, k.d, apple));
  EXPECT_EQ(visible_index(k.d, apple), -1);  // hidden behind the door
  // even when named directly (a stale visible list), the apple cannot be taken out
  k.d.visible.clear();
  k.d.visible.push_back(static_cast<std::uint16_t>(apple));
  EXPECT_EQ(step(k.m, k.d, make_action(ActionType::Pickup, 0)).failure, Failure::InsideClosed);
}

TEST(Receptacles, PutNeedsAHeldObjectAReceptacleAndRoom) {
  Kitchen k(TaskId::ToastBread);
  EXPECT_EQ(act(k.m, k.d, ActionType::Put, k.m.toaster).failure, Failure::HandEmpty);
  int loaf = -1;  // the whole loaf (not the pre-sliced heel)
  for (int i = 0; i < k.m.num_objects; ++i)
    if (k.d.type[i] == T::Bread && !k.d.sliced[i]) loaf = i;
  ASSERT_TRUE(act(k.m, k.d, ActionType::Pickup, loaf).action_ok);
  EXPECT_EQ(act(k.m, k.d, ActionType::Put, k.m.microwave).failure, Failure::ReceptacleClosed);
  EXPECT_EQ(act(k.m, k.d, ActionType::Put, k.m.toaster).failure,
            Failure::NoRoom);  // a loaf is too wide
  EXPECT_EQ(act(k.m, k.d, ActionType::Put, find_type(k.m, k.d, T::Knife)).failure,
            Failure::NotReceptacle);
  EXPECT_EQ(k.d.held_id, loaf);
  EXPECT_EQ(act(k.m, k.d, ActionType::Pickup, find_type(k.m, k.d, T::Knife)).failure,
            Failure::HandFull);
}

TEST(Receptacles, CarriedContentsRideAndStayContained) {
  Kitchen k(TaskId::ApplePlateTable);
  const int apple = find_type(k.m, k.d, T::Apple);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Pickup, apple).action_ok);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Put, k.m.plate).action_ok);
  EXPECT_EQ(k.d.parent[apple], k.m.plate);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Pickup, k.m.plate).action_ok);
  EXPECT_EQ(k.d.parent[apple], k.m.plate);
  EXPECT_EQ(visible_index(k.d, apple), -1);  // carried objects are not offered as targets
  // walk: the apple keeps its offset to the plate
  const engine::Vec3 off0 = k.d.pose[apple].p - k.d.pose[k.m.plate].p;
  step(k.m, k.d, make_action(ActionType::RotateLeft));
  const engine::Vec3 off1 = k.d.pose[apple].p - k.d.pose[k.m.plate].p;
  EXPECT_NEAR(off0.x, off1.x, 1e-5f);
  EXPECT_NEAR(off0.y, off1.y, 1e-5f);
  EXPECT_NEAR(off0.z, off1.z, 1e-5f);
  const StepResult r = act(k.m, k.d, ActionType::Put, k.m.dining_table);
  ASSERT_TRUE(r.action_ok);
  EXPECT_EQ(k.d.parent[k.m.plate], k.m.dining_table);
  EXPECT_EQ(k.d.parent[apple], k.m.plate);
  EXPECT_TRUE(r.success);
}

TEST(Microwave, MustBeClosedToRunAndHeatsItsContents) {
  Kitchen k(TaskId::CookPotato);
  const int potato = find_type(k.m, k.d, T::Potato);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Open, k.m.microwave).action_ok);
  EXPECT_EQ(act(k.m, k.d, ActionType::ToggleOn, k.m.microwave).failure, Failure::MustBeClosed);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Pickup, potato).action_ok);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Put, k.m.microwave).action_ok);
  EXPECT_EQ(k.d.parent[potato], k.m.microwave);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Close, k.m.microwave).action_ok);
  ASSERT_TRUE(act(k.m, k.d, ActionType::ToggleOn, k.m.microwave).action_ok);
  EXPECT_EQ(k.d.heat_steps[potato], 1);
  // opening stops it
  ASSERT_TRUE(act(k.m, k.d, ActionType::Open, k.m.microwave).action_ok);
  EXPECT_FALSE(k.d.toggled[k.m.microwave]);
  EXPECT_EQ(k.d.heat_steps[potato], 1);
  act(k.m, k.d, ActionType::Close, k.m.microwave);
  act(k.m, k.d, ActionType::ToggleOn, k.m.microwave);
  for (int s = 0; s < kCookSteps && !k.d.done; ++s) wait(k.m, k.d);
  EXPECT_TRUE(k.d.cooked[potato]);
}

TEST(Toaster, ToastsABreadSliceButTheMicrowaveOnlyWarmsIt) {
  Kitchen k(TaskId::ToastBread);
  const int slice = find_type(k.m, k.d, T::BreadSliced);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Pickup, slice).action_ok);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Open, k.m.microwave).action_ok);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Put, k.m.microwave).action_ok);
  act(k.m, k.d, ActionType::Close, k.m.microwave);
  ASSERT_TRUE(act(k.m, k.d, ActionType::ToggleOn, k.m.microwave).action_ok);
  for (int s = 0; s < 2 * kCookSteps; ++s) wait(k.m, k.d);
  EXPECT_EQ(k.d.temperature[slice], 1);
  EXPECT_FALSE(k.d.cooked[slice]);
  EXPECT_FALSE(k.d.done);
  // the toaster toasts a second slice after kCookSteps heated steps
  const int slice2 = find_type(k.m, k.d, T::BreadSliced, 1);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Pickup, slice2).action_ok);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Put, k.m.toaster).action_ok);
  EXPECT_EQ(k.d.parent[slice2], k.m.toaster);
  ASSERT_TRUE(act(k.m, k.d, ActionType::ToggleOn, k.m.toaster).action_ok);
  for (int s = 1; s < kCookSteps; ++s) {
    EXPECT_FALSE(k.d.cooked[slice2]);
    wait(k.m, k.d);
  }
  EXPECT_TRUE(k.d.cooked[slice2]);
  EXPECT_TRUE(k.d.success);
}

TEST(Water, FillNeedsAFillableObjectInTheSink) {
  Kitchen k(TaskId::FillCup);
  const int cup = find_type(k.m, k.d, T::Cup);
  EXPECT_EQ(act(k.m, k.d, ActionType::Fill, cup).failure, Failure::NotInSink);
  EXPECT_EQ(act(k.m, k.d, ActionType::Fill, find_type(k.m, k.d, T::Knife)).failure,
            Failure::NotFillable);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Pickup, cup).action_ok);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Put, k.m.sink_basin).action_ok);
  EXPECT_EQ(k.d.parent[cup], k.m.sink_basin);
  const StepResult r = act(k.m, k.d, ActionType::Fill, cup);
  EXPECT_TRUE(r.action_ok);
  EXPECT_TRUE(k.d.filled[cup]);
  EXPECT_TRUE(r.success);
}

TEST(Water, RunningFaucetCleansAndFillsWhatIsInTheBasin) {
  Kitchen k(TaskId::FillCup);
  const int pan = find_type(k.m, k.d, T::Pan);
  ASSERT_TRUE(k.d.dirty[pan]);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Pickup, pan).action_ok);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Put, k.m.sink_basin).action_ok);
  wait(k.m, k.d);
  EXPECT_TRUE(k.d.dirty[pan]);  // no water yet
  ASSERT_TRUE(act(k.m, k.d, ActionType::ToggleOn, find_type(k.m, k.d, T::Faucet)).action_ok);
  EXPECT_FALSE(k.d.dirty[pan]);
  EXPECT_FALSE(k.d.filled[pan]);  // a pan is not fillable
  const int cup = find_type(k.m, k.d, T::Cup);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Pickup, cup).action_ok);
  const StepResult r = act(k.m, k.d, ActionType::Put, k.m.sink_basin);
  ASSERT_TRUE(r.action_ok);
  EXPECT_TRUE(k.d.filled[cup]);
  EXPECT_TRUE(r.success);
}

TEST(Slicing, NeedsAKnifeAndConservesObjectsByTheSliceRule) {
  Kitchen k(TaskId::SliceBread);
  const int bread = find_type(k.m, k.d, T::Bread);
  EXPECT_EQ(act(k.m, k.d, ActionType::Slice, bread).failure, Failure::NeedsKnife);
  const int knife = find_type(k.m, k.d, T::Knife);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Pickup, knife).action_ok);
  EXPECT_EQ(act(k.m, k.d, ActionType::Slice, find_type(k.m, k.d, T::Cup)).failure,
            Failure::NotSliceable);
  const int before = active_count(k.m, k.d);
  const engine::Aabb loaf = k.d.aabb[bread];
  const StepResult r = act(k.m, k.d, ActionType::Slice, bread);
  ASSERT_TRUE(r.action_ok);
  EXPECT_TRUE(r.success);
  EXPECT_TRUE(k.d.sliced[bread]);
  EXPECT_EQ(active_count(k.m, k.d), before + 5);  // 5 slices; the loaf stays as its end piece
  const ObjectSpec& s = k.m.objects[bread];
  for (int j = 0; j < s.num_slices; ++j) {
    const int id = s.first_slice + j;
    EXPECT_EQ(k.d.type[id], T::BreadSliced);
    EXPECT_TRUE(k.d.active[id]);
    EXPECT_GE(k.d.aabb[id].lo.x, loaf.lo.x - 1e-5f);  // slices fill the loaf's old bounds
    EXPECT_LE(k.d.aabb[id].hi.x, loaf.hi.x + 1e-5f);
  }
  EXPECT_LE(k.d.aabb[bread].hi.x, loaf.hi.x + 1e-5f);
}

TEST(Slicing, SecondSliceFailsAndTheKnifeCracksTheEgg) {
  Kitchen k(TaskId::SliceLettuceTomato);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Pickup, find_type(k.m, k.d, T::Knife)).action_ok);
  const int tomato = find_type(k.m, k.d, T::Tomato);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Slice, tomato).action_ok);
  EXPECT_EQ(act(k.m, k.d, ActionType::Slice, tomato).failure, Failure::AlreadySliced);
  int slices = 0;
  for (int i = 0; i < k.m.num_objects; ++i)
    slices += k.d.active[i] && k.d.type[i] == T::TomatoSliced;
  EXPECT_EQ(slices, 7);
  const int egg = find_type(k.m, k.d, T::Egg);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Open, k.m.fridge).action_ok);
  ASSERT_TRUE(act(k.m, k.d, ActionType::Slice, egg).action_ok);
  EXPECT_TRUE(k.d.broken[egg]);
  EXPECT_EQ(act(k.m, k.d, ActionType::Slice, egg).failure, Failure::AlreadySliced);
}

TEST(Containment, IsDerivedFromGeometryNotFromPut) {
  Kitchen k(TaskId::ApplePlateTable);
  const int apple = find_type(k.m, k.d, T::Apple);
  const int counter = k.d.parent[apple];
  ASSERT_NE(counter, kNone);
  EXPECT_EQ(k.d.type[counter], T::CounterTop);
  // move the apple by hand onto the plate's surface: containment follows the geometry
  const engine::Aabb pb = k.d.aabb[k.m.plate];
  const engine::Vec3 target{(pb.lo.x + pb.hi.x) / 2, pb.hi.y + kRestGap + 0.04f,
                            (pb.lo.z + pb.hi.z) / 2};
  move_with_contents(k.m, k.d, apple, target - k.d.pose[apple].p);
  update_containment(k.m, k.d);
  EXPECT_EQ(k.d.parent[apple], k.m.plate);
  // lifted 5 cm above it, it rests on nothing
  move_with_contents(k.m, k.d, apple, {0, 0.05f, 0});
  update_containment(k.m, k.d);
  EXPECT_EQ(k.d.parent[apple], kNone);
}

}  // namespace
}  // namespace kitchen
