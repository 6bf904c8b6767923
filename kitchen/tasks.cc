// The task table (the paper's appendix "Task Details"): one row per task (see tasks.h).
#include "kitchen/tasks.h"

#include <initializer_list>
#include <stdexcept>
#include <string>

namespace kitchen {

namespace {

using T = ObjectType;
using A = ActionType;
using S = ScriptTarget;

constexpr TaskObjects objects(std::initializer_list<T> l) {
  TaskObjects o{};
  for (T t : l) o.types[o.count++] = t;
  return o;
}
constexpr TaskFixtures fixtures(std::initializer_list<T> l) {
  TaskFixtures f{};
  for (T t : l) f.types[f.count++] = t;
  return f;
}
constexpr TaskScript script(std::initializer_list<ScriptStep> l) {
  TaskScript s{};
  for (const ScriptStep& k : l) s.steps[s.count++] = k;
  return s;
}
// Go to the first object of `type` and apply `a`; `required` as in ScriptStep.
constexpr ScriptStep on(A a, T type, const char* required = nullptr) {
  return ScriptStep{false, a, S::Type, type, required};
}
constexpr ScriptStep on(A a, S target, const char* required = nullptr) {
  return ScriptStep{false, a, target, T::Floor, required};
}
constexpr ScriptStep wait_effects() {
  return ScriptStep{true, A::LookDown, S::Type, T::Floor, nullptr};
}

// ---- success predicates ----

template <class Pred>
bool any(const Model& m, const Data& d, Pred pred) {
  for (int i = 0; i < m.num_objects; ++i)
    if (d.active[i] && pred(i)) return true;
  return false;
}
bool sliced(const Model& m, const Data& d, T t) {
  return any(m, d, [&](int i) { return d.type[i] == t && d.sliced[i]; });
}
bool on_plate(const Model& m, const Data& d, T t) {
  return any(m, d, [&](int i) { return d.type[i] == t && !d.held[i] && d.parent[i] == m.plate; });
}

bool slice_bread_done(const Model& m, const Data& d) {
  return sliced(m, d, T::Bread);
}
bool slice_lettuce_tomato_done(const Model& m, const Data& d) {
  return sliced(m, d, T::Lettuce) && sliced(m, d, T::Tomato);
}
bool slice_apple_potato_lettuce_done(const Model& m, const Data& d) {
  return sliced(m, d, T::Apple) && sliced(m, d, T::Potato) && sliced(m, d, T::Lettuce);
}
bool cook_potato_done(const Model& m, const Data& d) {
  return any(m, d, [&](int i) {
    return (d.type[i] == T::Potato || d.type[i] == T::PotatoSliced) && d.cooked[i];
  });
}
bool fill_cup_done(const Model& m, const Data& d) {
  return any(m, d, [&](int i) { return d.type[i] == T::Cup && d.filled[i]; });
}
bool toast_bread_done(const Model& m, const Data& d) {
  return any(m, d, [&](int i) { return d.type[i] == T::BreadSliced && d.cooked[i]; });
}
bool apple_plate_table_done(const Model& m, const Data& d) {
  return m.plate != kNone && !d.held[m.plate] && d.parent[m.plate] == m.dining_table &&
         on_plate(m, d, T::Apple);
}
bool make_salad_done(const Model& m, const Data& d) {
  if (m.plate == kNone || d.held[m.plate]) return false;
  return on_plate(m, d, T::TomatoSliced) && on_plate(m, d, T::LettuceSliced);
}

// ---- the table, in TaskId order ----

// clang-format off
constexpr TaskDef kTasks[] = {
  {TaskId::SliceBread, "slice-bread", "a Bread is sliced",
   objects({T::Plate, T::Bread, T::Egg, T::Cup, T::Pot, T::Pan, T::Tomato, T::Knife}),
   fixtures({T::CounterTop}), 0, slice_bread_done,
   script({on(A::Pickup, T::Knife, "pickup knife"), on(A::Slice, T::Bread)})},
  {TaskId::SliceLettuceTomato, "slice-lettuce-tomato", "a Lettuce and a Tomato are sliced",
   objects({T::Plate, T::Bread, T::Spatula, T::Egg, T::Cup, T::Pot, T::Pan, T::Tomato,
            T::Lettuce, T::Knife}),
   fixtures({T::CounterTop}), 0, slice_lettuce_tomato_done,
   script({on(A::Pickup, T::Knife, "pickup knife"), on(A::Slice, T::Lettuce, "slice lettuce"),
           on(A::Slice, T::Tomato)})},
  {TaskId::SliceApplePotatoLettuce, "slice-apple-potato-lettuce",
   "an Apple, a Potato and a Lettuce are sliced",
   objects({T::Plate, T::Bread, T::Potato, T::Egg, T::Cup, T::Pot, T::Pan, T::Tomato,
            T::Lettuce, T::Apple, T::Knife}),
   fixtures({T::CounterTop}), 0, slice_apple_potato_lettuce_done,
   script({on(A::Pickup, T::Knife, "pickup knife"), on(A::Slice, T::Lettuce, "slice lettuce"),
           on(A::Slice, T::Apple, "slice apple"), on(A::Slice, T::Potato)})},
  {TaskId::CookPotato, "cook-potato", "a Potato (or potato slice) is cooked",
   objects({T::Plate, T::Bread, T::Potato, T::Egg, T::Cup, T::Pot, T::Pan, T::Tomato, T::Knife}),
   fixtures({T::StoveBurner, T::StoveKnob}), 0, cook_potato_done,
   script({on(A::Pickup, T::Potato, "pickup potato"), on(A::Put, S::Pot, "put potato in pot"),
           on(A::ToggleOn, S::KnobUnderPot, "turn on knob"), wait_effects()})},
  {TaskId::FillCup, "fill-cup", "a Cup is filled with water",
   objects({T::Bread, T::Egg, T::Cup, T::Pot, T::Pan, T::Tomato, T::Knife}),
   fixtures({T::CounterTop, T::Faucet, T::Sink, T::SinkBasin}), 0, fill_cup_done,
   script({on(A::Pickup, T::Cup, "pickup cup"), on(A::Put, S::SinkBasin, "put cup in sink"),
           on(A::Fill, T::Cup)})},
  // 2 Bread: a whole loaf and the heel of the pre-sliced one
  {TaskId::ToastBread, "toast-bread", "a BreadSliced is cooked (toasted)",
   objects({T::Bread, T::Bread, T::Egg, T::Cup, T::Pot, T::Pan, T::Tomato, T::Knife}),
   fixtures({T::CounterTop, T::Toaster}), kLayoutPreslicedLoaf, toast_bread_done,
   script({on(A::Pickup, T::BreadSliced, "pickup bread slice"),
           on(A::Put, S::Toaster, "put slice in toaster"),
           on(A::ToggleOn, S::Toaster, "turn on toaster"), wait_effects()})},
  {TaskId::ApplePlateTable, "apple-plate-table",
   "an Apple rests on the Plate and the Plate on the DiningTable",
   objects({T::Plate, T::Bread, T::Spatula, T::Egg, T::Cup, T::Pot, T::Pan, T::Apple, T::Knife}),
   fixtures({T::CounterTop}), kLayoutAppleOnCounter, apple_plate_table_done,
   script({on(A::Pickup, T::Apple, "pickup apple"), on(A::Put, S::Plate, "put apple on plate"),
           on(A::Pickup, S::Plate, "pickup plate"), on(A::Put, S::DiningTable)})},
  // Tomato and Lettuce start sliced (their heels count as 1 each)
  {TaskId::MakeSalad, "make-salad", "a TomatoSliced and a LettuceSliced rest on the Plate",
   objects({T::Bread, T::Bread, T::Plate, T::Spatula, T::Egg, T::Cup, T::Pot, T::Pan,
            T::Tomato, T::Lettuce, T::Knife}),
   fixtures({T::CounterTop}), kLayoutSaladTable, make_salad_done,
   script({on(A::Pickup, T::TomatoSliced, "pickup tomato slice"),
           on(A::Put, S::Plate, "put tomato slice on plate"),
           on(A::Pickup, T::LettuceSliced, "pickup lettuce slice"), on(A::Put, S::Plate)})},
};
// clang-format on

constexpr bool table_in_id_order() {
  for (int t = 0; t < kNumTasks; ++t)
    if (static_cast<int>(kTasks[t].id) != t) return false;
  return true;
}
static_assert(sizeof kTasks / sizeof kTasks[0] == kNumTasks, "one task row per TaskId");
static_assert(table_in_id_order(), "task rows must be in TaskId order");

}  // namespace

const TaskDef& task_def(TaskId task) {
  const int t = static_cast<int>(task);
  if (t < 0 || t >= kNumTasks)
    throw std::out_of_range("kitchen: unknown task id " + std::to_string(t));
  return kTasks[t];
}

const char* task_slug(TaskId t) {
  return static_cast<int>(t) < kNumTasks ? kTasks[static_cast<int>(t)].slug : "?";
}

bool parse_task(const std::string& slug, TaskId* out) {
  for (const TaskDef& t : kTasks)
    if (slug == t.slug) {
      *out = t.id;
      return true;
    }
  return false;
}

std::string task_list() {
  std::string s;
  for (const TaskDef& t : kTasks) s += (s.empty() ? "" : ", ") + std::string(t.slug);
  return s;
}

TaskObjects task_objects(TaskId task) {
  return task_def(task).objects;
}

const char* task_goal(TaskId task) {
  return task_def(task).goal;
}

bool task_success(const Model& m, const Data& d) {
  return task_def(m.task).success(m, d);
}

}  // namespace kitchen
