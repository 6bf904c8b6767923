// The interaction dataset of the representation probe (paper section 5.2, appendix
// "Interaction Dataset"): object patches from first-person frames with ground-truth labels.
//
//   agent::DatasetConfig c;  c.seed = 1;               // c.random_samples = 4000 (the paper)
//   agent::Dataset ds = agent::build_dataset(c);        // scripted sequences + random play
//   agent::save_dataset("runs/interactions.lkds", ds);  // NAME.tmp, then rename
//   agent::Dataset back = agent::load_dataset("runs/interactions.lkds");  // FormatError
//   for (const agent::ObjectSample& o : ds.objects) o.category, o.props, o.contain, ...
//   const std::uint8_t* p = agent::patch(ds, k);        // patch_size^2 gray bytes
//
// What is in it (docs/probe.md has the full story and the counts):
//  - scripted sequences: the abstract tasks pickup X, toggleon X, open X, fill X with Y,
//    place X in Y, slice X with Y, cook X in Y on Z, enumerated from the catalog affordances
//    over the interactable objects of each of the 8 task kitchens, navigated with
//    kitchen::teleport_to, executed with kitchen::step until the first failed action; both
//    successful and unsuccessful sequences are kept;
//  - the kitchens run with KitchenConfig::end_on_success = false, so a sequence or random
//    episode that completes its kitchen's task goes on (the filled cup of fill-cup, the
//    cooked potato of cook-potato stay in view for the steps that follow);
//  - random play: kitchen::RandomPolicy in episodes of up to 500 steps, round-robin over the
//    8 kitchens, until `random_samples` interaction steps (action type >= 8) were taken.
// Every executed action is a Tuple (state frame, action, next-state frame). A Frame is one
// rendered observation (kitchen::observe, Visibility::Geometric): its visible objects'
// patches and labels. Frames are shared: the next state of one action is the state of the
// next when nothing (teleport, navigation) happened in between.
// Labels per object (from kitchen::oracle_features at the frame): category (the ObjectType
// value, kitchen::kNumObjectTypes classes), 6 properties (bit k of props: kPropertyNames),
// 2 containment relations (bit k of contain: kContainmentNames).
// Deterministic from the seed: the same config gives the same bytes (hash_dataset).
// A tool, not a hot path: it grows std::vectors.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "kitchen/model.h"
#include "kitchen/observation_contract.h"

namespace agent {

inline constexpr int kNumCategories = kitchen::kObjectCategories;
inline constexpr int kNumProperties = 6;
inline constexpr int kNumContainment = 2;
// bit order of ObjectSample::props / ::contain
inline constexpr const char* kPropertyNames[kNumProperties] = {"open",   "toggled", "cooked",
                                                               "sliced", "filled",  "dirty"};
inline constexpr const char* kContainmentNames[kNumContainment] = {"inside", "contains"};
// File format version (docs/probe.md "File format"); bump on any change of the bytes.
// 2: the header's spare u32 holds the kitchen layout (version 1 files read as layout 1).
inline constexpr std::uint32_t kDatasetVersion = 2;
// Head-wait steps a successful fill or cook sequence spends looking at its result: the
// state change happens in one step, so without them the filled/cooked object is in about
// one frame per sequence (docs/probe.md "Scripted sequences").
inline constexpr int kInspectSteps = 8;

// The seven abstract task kinds, in the paper's order.
enum class TaskKind : std::uint8_t { Pickup, ToggleOn, Open, Fill, Place, Slice, Cook };
inline constexpr int kNumTaskKinds = 7;
const char* task_kind_name(TaskKind k);  // "pickup", "toggleon", ...

enum class Source : std::uint8_t { Scripted = 0, Random = 1 };

struct ObjectSample {
  std::uint16_t object_id;  // id in its kitchen (diagnostics only)
  std::uint8_t category;    // kitchen::ObjectType value
  std::uint8_t props;       // bit k: kPropertyNames[k] holds
  std::uint8_t contain;     // bit k: kContainmentNames[k] holds
  std::uint8_t pad[3];
};

struct Frame {
  std::uint32_t first_object;  // into Dataset::objects
  std::uint16_t num_objects;
  std::uint8_t kitchen;  // kitchen::TaskId of the kitchen it was rendered in
  std::uint8_t source;   // Source
};

struct Tuple {
  std::uint32_t before, after;  // frame indices
  std::uint32_t sequence;       // index into Dataset::sequences; kNoSequence for random play
  std::uint8_t action, target;  // kitchen::Action as executed
  std::uint8_t ok;              // StepResult::action_ok
  std::uint8_t source;          // Source
};
inline constexpr std::uint32_t kNoSequence = 0xFFFFFFFFu;

struct Sequence {
  std::uint32_t task;  // index into Dataset::task_names (the unique abstract-task instance)
  std::uint8_t kitchen, kind, success, pad;
  std::uint32_t first_tuple, num_tuples;
};

struct DatasetConfig {
  std::uint64_t seed = 1;
  int random_samples = 4000;            // paper: 4,000 random interaction samples
  int episode_steps = 500;              // paper: random episodes of 500 steps
  int patch_size = 32;                  // kitchen::kPatchSmall (the paper's default patch)
  bool scripted = true;                 // include the scripted sequences
  int max_sequences = -1;               // cap on scripted sequences (tests); -1 = all
  int stride = 1;                       // run every stride-th manifestation of each kitchen (tests)
  int kitchens = 8;                     // N task kitchens (tests use fewer); 1..8
  int first_kitchen = 0;                // ... from this TaskId on (tests); first + N <= 8
  int layout = kitchen::kLatestLayout;  // the kitchens' homes: those of the encoders probed
};

struct DatasetCounts {
  int unique_tasks = 0;          // distinct "place Tomato in Plate" strings
  int sequences = 0;             // executed scripted sequences
  int successful_sequences = 0;  // ... that reached their goal
  int scripted_tuples = 0;       // (state, action, next state) tuples of those sequences
  int random_samples = 0;        // random-play interaction tuples
  int frames = 0, objects = 0;
};

struct Dataset {
  std::uint64_t seed = 0;
  int patch_size = 32;
  int layout = kitchen::kLatestLayout;  // the kitchen layout its frames were rendered in
  std::vector<std::string> task_names;  // unique abstract-task instances, sorted
  std::vector<Sequence> sequences;
  std::vector<Tuple> tuples;
  std::vector<Frame> frames;
  std::vector<ObjectSample> objects;
  std::vector<std::uint8_t> patches;  // objects.size() x patch_size^2
};

inline const std::uint8_t* patch(const Dataset& ds, std::size_t k) {
  return ds.patches.data() + k * static_cast<std::size_t>(ds.patch_size) * ds.patch_size;
}

// Throws std::invalid_argument for bad config values (one line).
Dataset build_dataset(const DatasetConfig& c);
DatasetCounts counts(const Dataset& ds);
std::uint64_t hash_dataset(const Dataset& ds);
// Writes NAME atomically (NAME.tmp, fsync, rename). Throws agent::FormatError on I/O errors.
void save_dataset(const std::string& path, const Dataset& ds);
// Validates counts (before allocating), checksums, trailing bytes and every index, id and
// action; throws agent::FormatError (one line).
Dataset load_dataset(const std::string& path);

}  // namespace agent
