// Task object lists (the paper's appendix "Task Details"), slugs and success predicates.
#include "kitchen/tasks.h"

#include <initializer_list>

#include "kitchen/data.h"
#include "kitchen/step.h"

namespace kitchen {

namespace {
TaskObjects make(std::initializer_list<ObjectType> l) {
  TaskObjects o{};
  for (ObjectType t : l) o.types[o.count++] = t;
  return o;
}
}  // namespace

const char* task_slug(TaskId t) {
  switch (t) {
#define LK_X(name, slug) \
  case TaskId::name:     \
    return slug;
    LK_TASKS(LK_X)
#undef LK_X
  }
  return "?";
}

bool parse_task(const std::string& slug, TaskId* out) {
#define LK_X(name, s)    \
  if (slug == s) {       \
    *out = TaskId::name; \
    return true;         \
  }
  LK_TASKS(LK_X)
#undef LK_X
  return false;
}

std::string task_list() {
  std::string s;
#define LK_X(name, slug) s += (s.empty() ? "" : ", ") + std::string(slug);
  LK_TASKS(LK_X)
#undef LK_X
  return s;
}

TaskObjects task_objects(TaskId task) {
  using T = ObjectType;
  switch (task) {
    case TaskId::SliceBread:
      return make({T::Plate, T::Bread, T::Egg, T::Cup, T::Pot, T::Pan, T::Tomato, T::Knife});
    case TaskId::SliceLettuceTomato:
      return make({T::Plate, T::Bread, T::Spatula, T::Egg, T::Cup, T::Pot, T::Pan, T::Tomato,
                   T::Lettuce, T::Knife});
    case TaskId::SliceApplePotatoLettuce:
      return make({T::Plate, T::Bread, T::Potato, T::Egg, T::Cup, T::Pot, T::Pan, T::Tomato,
                   T::Lettuce, T::Apple, T::Knife});
    case TaskId::CookPotato:
      return make(
          {T::Plate, T::Bread, T::Potato, T::Egg, T::Cup, T::Pot, T::Pan, T::Tomato, T::Knife});
    case TaskId::FillCup:
      return make({T::Bread, T::Egg, T::Cup, T::Pot, T::Pan, T::Tomato, T::Knife});
    case TaskId::ToastBread:  // 2 Bread: a whole loaf and the heel of the pre-sliced one
      return make({T::Bread, T::Bread, T::Egg, T::Cup, T::Pot, T::Pan, T::Tomato, T::Knife});
    case TaskId::ApplePlateTable:
      return make(
          {T::Plate, T::Bread, T::Spatula, T::Egg, T::Cup, T::Pot, T::Pan, T::Apple, T::Knife});
    case TaskId::MakeSalad:  // Tomato and Lettuce start sliced (their heels count as 1 each)
      return make({T::Bread, T::Bread, T::Plate, T::Spatula, T::Egg, T::Cup, T::Pot, T::Pan,
                   T::Tomato, T::Lettuce, T::Knife});
  }
  return TaskObjects{};
}

const char* task_goal(TaskId task) {
  switch (task) {
    case TaskId::SliceBread:
      return "a Bread is sliced";
    case TaskId::SliceLettuceTomato:
      return "a Lettuce and a Tomato are sliced";
    case TaskId::SliceApplePotatoLettuce:
      return "an Apple, a Potato and a Lettuce are sliced";
    case TaskId::CookPotato:
      return "a Potato (or potato slice) is cooked";
    case TaskId::FillCup:
      return "a Cup is filled with water";
    case TaskId::ToastBread:
      return "a BreadSliced is cooked (toasted)";
    case TaskId::ApplePlateTable:
      return "an Apple rests on the Plate and the Plate on the DiningTable";
    case TaskId::MakeSalad:
      return "a TomatoSliced and a LettuceSliced rest on the Plate";
  }
  return "?";
}

bool task_success(const Model& m, const Data& d) {
  using T = ObjectType;
  auto any = [&](auto pred) {
    for (int i = 0; i < m.num_objects; ++i)
      if (d.active[i] && pred(i)) return true;
    return false;
  };
  auto sliced = [&](T t) { return any([&](int i) { return d.type[i] == t && d.sliced[i]; }); };
  switch (m.task) {
    case TaskId::SliceBread:
      return sliced(T::Bread);
    case TaskId::SliceLettuceTomato:
      return sliced(T::Lettuce) && sliced(T::Tomato);
    case TaskId::SliceApplePotatoLettuce:
      return sliced(T::Apple) && sliced(T::Potato) && sliced(T::Lettuce);
    case TaskId::CookPotato:
      return any([&](int i) {
        return (d.type[i] == T::Potato || d.type[i] == T::PotatoSliced) && d.cooked[i];
      });
    case TaskId::FillCup:
      return any([&](int i) { return d.type[i] == T::Cup && d.filled[i]; });
    case TaskId::ToastBread:
      return any([&](int i) { return d.type[i] == T::BreadSliced && d.cooked[i]; });
    case TaskId::ApplePlateTable:
      return m.plate != kNone && !d.held[m.plate] && d.parent[m.plate] == m.dining_table &&
             any([&](int i) {
               return d.type[i] == T::Apple && !d.held[i] && d.parent[i] == m.plate;
             });
    case TaskId::MakeSalad: {
      if (m.plate == kNone || d.held[m.plate]) return false;
      auto on_plate = [&](T t) {
        return any([&](int i) { return d.type[i] == t && !d.held[i] && d.parent[i] == m.plate; });
      };
      return on_plate(T::TomatoSliced) && on_plate(T::LettuceSliced);
    }
  }
  return false;
}

}  // namespace kitchen
