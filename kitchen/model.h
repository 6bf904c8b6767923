// kitchen::Model: everything about one task's kitchen that never changes during episodes.
//
//   kitchen::TaskId task;
//   if (!kitchen::parse_task("cook-potato", &task)) ...        // unknown slug: false
//   kitchen::Model m = kitchen::build_model(task, kitchen::KitchenConfig{});
//   for (int i = 0; i < m.num_objects; ++i) m.objects[i].type, m.objects[i].shape ...
//
// Object ids are indices into m.objects (and into every per-object array of Data): the
// fixed furniture first, then the task's small objects, then the preallocated slice slots.
// `interactable` marks the paper's interactable types for this task: only those can appear
// in d.visible (the rest is scenery: it blocks, occludes and is drawn, but is never a
// target). Build once; the model is read-only afterwards (no mutable state at all).
#pragma once

#include <cstdint>
#include <string>

#include "engine/math.h"
#include "engine/shape.h"
#include "kitchen/catalog.h"
#include "kitchen/observation_contract.h"

namespace kitchen {

// Objects per kitchen: the largest task (slice-apple-potato-lettuce: 26 fixtures + 11 small
// objects + 22 slice slots = 59) plus headroom; build_model throws arena::CapacityError past it.
inline constexpr int kMaxObjects = 80;
// kMaxVisible and kOracleFeatures: kitchen/observation_contract.h.
inline constexpr std::uint16_t kNone = 0xFFFF;  // "no object" (parent, held)

// The tasks, in id order; their definitions (slug, objects, predicate, solver script) are
// the rows of kitchen/tasks.cc's table (kitchen/tasks.h).
// clang-format off
#define LK_TASKS(X) \
  X(SliceBread) X(SliceLettuceTomato) X(SliceApplePotatoLettuce) X(CookPotato) X(FillCup) \
  X(ToastBread) X(ApplePlateTable) X(MakeSalad)
// clang-format on
enum class TaskId : std::uint8_t {
#define LK_X(name) name,
  LK_TASKS(LK_X)
#undef LK_X
};
#define LK_X(name) +1
inline constexpr int kNumTasks = 0 LK_TASKS(LK_X);
#undef LK_X
// The task's slug ("cook-potato"); "?" for an id past the table.
const char* task_slug(TaskId t);
// Slug -> id; false for an unknown slug.
bool parse_task(const std::string& slug, TaskId* out);
// "slice-bread, slice-lettuce-tomato, ..." for error messages.
std::string task_list();

// How d.visible is produced: by kitchen's geometric test in reset/step, or by the
// renderer's observe() from the instance buffer (then step/reset leave it alone). The two
// rendered modes differ in what must exceed kMinVisiblePixels: Rendered, the object's
// rendered pixel count (what the agents train with by default); RenderedBox, the area of the
// bounding box of those pixels, AI2-THOR's "Min Bounding Box Proportion 50/(300 x 300)" in
// the paper's environment table (docs/kitchen.md "Visibility").
enum class Visibility : std::uint8_t { Geometric = 0, Rendered = 1, RenderedBox = 2 };
inline bool renders_visible(Visibility v) {
  return v != Visibility::Geometric;
}
// "geometric", "rendered" and "pixel-box": the modes' names in configurations and flags.
const char* visibility_name(Visibility v);
bool parse_visibility(const std::string& name, Visibility* out);
// Only the rendered modes, the ones a training run can ask for.
bool parse_rendered_visibility(const std::string& name, Visibility* out);

// Layouts (KitchenConfig::layout): revisions of the small objects' homes and shapes
// (docs/kitchen.md "Layout"). 1 is the first; 2 puts the knife on the dining table and
// apple-plate-table's apple and plate on the NW counter, nearer what they are used with
// (docs/task_difficulty.md "Placement"), and has the round sliceable objects collide as
// boxes. Runs, checkpoints and traces record theirs, so each replays in its kitchen.
inline constexpr int kFirstLayout = 1;
inline constexpr int kLatestLayout = 2;
// (long long: a file's u32 field and an option's int both fit)
inline bool valid_layout(long long layout) {
  return layout >= kFirstLayout && layout <= kLatestLayout;
}
// The one message for a layout this build does not have ("layout 3 does not exist (this
// build has 1 to 2)"), and the check that every reader of a layout makes with it (a run's
// config, config.txt, traces, the Python envs, build_model): std::invalid_argument.
std::string layout_error(long long layout);
void check_layout(int layout);

struct KitchenConfig {
  Visibility visibility = Visibility::Geometric;
  int layout = kLatestLayout;  // valid_layout (build_model refuses others)
  int max_steps = 500;         // the paper's episode limit; then truncated
  float step_penalty = 0.04f;  // the paper's time-step penalty
  float success_reward = 1.0f;
  // true: the step on which the task predicate first holds ends the episode (the paper).
  // false: that step still reports success (and its reward) once, but the episode goes on
  // until max_steps, so the state that completed the task can be seen and acted on (the
  // interaction dataset, agent/dataset.h). Traces record it (docs/formats.md "Trace").
  bool end_on_success = true;
};

// Agent and camera constants (the paper's AI2-THOR settings where it gives them).
inline constexpr float kGridStep = 0.25f;        // m per move
inline constexpr float kAgentRadius = 0.2f;      // agent body cylinder
inline constexpr float kAgentHeight = 1.6f;      // agent body cylinder height
inline constexpr float kEyeHeight = 1.5f;        // camera height above the floor
inline constexpr float kMaxInteractDist = 1.5f;  // eye to nearest point of the target's bounds
inline constexpr float kFovDeg = 90.0f;          // vertical = horizontal (square image)
inline constexpr int kImageSize = 300;           // the frame the 50-pixel threshold refers to
inline constexpr float kMinVisiblePixels = 50.0f;
inline constexpr int kNumPitches = 5;  // pitch index 0..4 = -60,-30,0,+30,+60 degrees
inline constexpr int kPitchZeroIndex = 2;
// Room grid: cell centres at x,z = (i - kGridHalf) * kGridStep, i in [0, kGridCells).
inline constexpr int kGridHalf = 9;
inline constexpr int kGridCells = 2 * kGridHalf + 1;  // 19 x 19 cells over the 5 m room
inline constexpr int kNumSpawns = 81;                 // the paper's 81 spawn positions
inline constexpr float kRoomHalf = 2.5f;              // room is [-2.5, 2.5]^2, walls outside

// One object instance of this kitchen.
struct ObjectSpec {
  ObjectType type;
  bool interactable;       // one of the task's interactable objects (may be in d.visible)
  bool initially_active;   // false for slice slots not yet produced
  engine::Pose pose0;      // pose at reset
  engine::Compound shape;  // collision shape in the object frame (whole, unsliced object)
  engine::Vec3 half;       // half extents of the bounds, object frame
  Regions regions;         // receptacle regions, object frame
  // slicing: the slots of this object's slices (first_slice .. first_slice+num_slices-1)
  std::uint16_t first_slice;
  std::uint8_t num_slices;
  std::uint16_t slice_of;  // for a slice slot: the object it comes from (else kNone)
  std::uint16_t link;      // StoveKnob: the burner it lights; StoveBurner: its knob
  // initial states (docs/kitchen.md "Initial state")
  bool dirty0, sliced0, open0;
};

struct Model {
  TaskId task;
  KitchenConfig cfg;
  int num_objects = 0;
  ObjectSpec objects[kMaxObjects];
  // navigation: a cell is walkable when the agent cylinder misses all static furniture
  // (computed with FCL cylinder-vs-box at build time). Index = ix * kGridCells + iz.
  bool walkable[kGridCells * kGridCells];
  std::uint16_t spawn_cells[kNumSpawns];  // cell indices of the 81 spawn positions
  // occluders for geometric visibility: boxes of static furniture, world frame
  int num_occluders = 0;
  engine::Aabb occluders[kMaxObjects * 2];
  std::uint16_t occluder_owner[kMaxObjects * 2];
  // task objects by role (ids, kNone when absent), used by predicates and solvers
  std::uint16_t dining_table, plate, sink_basin, toaster, pot, fridge, microwave;
};

Model build_model(TaskId task, const KitchenConfig& cfg);

// Cell helpers.
inline float cell_coord(int i) {
  return static_cast<float>(i - kGridHalf) * kGridStep;
}
inline int cell_index(int ix, int iz) {
  return ix * kGridCells + iz;
}

}  // namespace kitchen
