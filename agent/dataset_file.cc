// The interaction dataset's hash and its versioned file format (see dataset.h).

#include <string>
#include <vector>

#include "agent/dataset.h"  // what this file defines (with dataset.cc)
#include "agent/serialize.h"
#include "engine/hash.h"
#include "kitchen/action.h"
#include "kitchen/model.h"

namespace agent {

namespace {

// "LKDS" little-endian: the first four bytes of every dataset file.
constexpr std::uint32_t kMagic = 0x53444B4Cu;
// Objects per file accepted by the loader: ~10x the full dataset (docs/probe.md); past it
// the file is refused as malformed rather than allocating gigabytes.
constexpr std::uint32_t kMaxFileObjects = 4u << 20;
// Unique task names per file: the enumeration yields a few hundred; past it: malformed.
constexpr std::uint32_t kMaxTaskNames = 1u << 16;

template <class T>
void hash_vec(engine::Hasher& h, const std::vector<T>& v) {
  h.add_pod(static_cast<std::uint64_t>(v.size()));
  if (!v.empty()) h.add(v.data(), v.size() * sizeof(T));
}

}  // namespace

std::uint64_t hash_dataset(const Dataset& ds) {
  engine::Hasher h;
  h.add_pod(ds.seed);
  h.add_pod(ds.patch_size);
  // layout 1 hashes as before layouts were recorded, so its datasets keep their hashes
  if (ds.layout != kitchen::kFirstLayout) h.add_pod(ds.layout);
  h.add_pod(static_cast<std::uint64_t>(ds.task_names.size()));
  for (const std::string& s : ds.task_names) h.add(s.data(), s.size() + 1);
  hash_vec(h, ds.sequences);
  hash_vec(h, ds.tuples);
  hash_vec(h, ds.frames);
  hash_vec(h, ds.objects);
  hash_vec(h, ds.patches);
  return h.finish();
}

// File layout (docs/probe.md "File format"): sections, each followed by its XXH64:
//   header: u32 magic "LKDS", u32 version, u32 patch_size, u32 layout, u64 seed,
//           u32 counts[5] = task names, sequences, tuples, frames, objects
//   task names (u32 length + bytes each) | sequences | tuples | frames | objects | patches
// (the records are the structs of dataset.h, little-endian, as laid out in memory).
void save_dataset(const std::string& path, const Dataset& ds) {
  Writer w;
  w.open(path);
  w.pod(kMagic);
  w.pod(kDatasetVersion);
  w.pod(static_cast<std::uint32_t>(ds.patch_size));
  w.pod(static_cast<std::uint32_t>(ds.layout));
  w.pod(ds.seed);
  const std::uint32_t n[5] = {
      static_cast<std::uint32_t>(ds.task_names.size()),
      static_cast<std::uint32_t>(ds.sequences.size()), static_cast<std::uint32_t>(ds.tuples.size()),
      static_cast<std::uint32_t>(ds.frames.size()), static_cast<std::uint32_t>(ds.objects.size())};
  w.bytes(n, sizeof n);
  w.section_end();
  for (const std::string& s : ds.task_names) w.str(s);
  w.section_end();
  w.bytes(ds.sequences.data(), ds.sequences.size() * sizeof(Sequence));
  w.section_end();
  w.bytes(ds.tuples.data(), ds.tuples.size() * sizeof(Tuple));
  w.section_end();
  w.bytes(ds.frames.data(), ds.frames.size() * sizeof(Frame));
  w.section_end();
  w.bytes(ds.objects.data(), ds.objects.size() * sizeof(ObjectSample));
  w.section_end();
  w.bytes(ds.patches.data(), ds.patches.size());
  w.section_end();
  w.commit();
}

Dataset load_dataset(const std::string& path) {
  Reader r(path);
  const auto bad = [&](const char* why) { return FormatError(path + ": " + why); };
  std::uint32_t magic = 0, version = 0, patch = 0, layout = 0;
  r.pod(&magic);
  if (magic != kMagic) throw bad("not a loadkit dataset (bad magic)");
  r.pod(&version);
  if (version < 1 || version > kDatasetVersion)
    throw bad(("dataset version " + std::to_string(version) + ", this build reads 1 to " +
               std::to_string(kDatasetVersion))
                  .c_str());
  r.pod(&patch);
  r.pod(&layout);  // version 1: 0, the only layout then
  if (version == 1) {
    if (layout != 0) throw bad("version 1 header with a nonzero spare field");
    layout = kitchen::kFirstLayout;
  }
  if (!kitchen::valid_layout(layout)) throw bad(kitchen::layout_error(layout).c_str());
  Dataset ds;
  ds.layout = static_cast<int>(layout);
  r.pod(&ds.seed);
  std::uint32_t n[5];
  r.bytes(n, sizeof n);
  r.section_end();
  if (patch != 32 && patch != 64) throw bad("bad patch size");
  ds.patch_size = static_cast<int>(patch);
  // every count against its cap and against what the rest of the file can hold, before
  // anything is allocated from it
  r.check_count("task name count", n[0], kMaxTaskNames, sizeof(std::uint32_t));
  r.check_count("sequence count", n[1], kMaxFileObjects, sizeof(Sequence));
  r.check_count("tuple count", n[2], kMaxFileObjects, sizeof(Tuple));
  r.check_count("frame count", n[3], kMaxFileObjects, sizeof(Frame));
  r.check_count("object count", n[4], kMaxFileObjects, sizeof(ObjectSample) + patch * patch);
  const std::uint64_t need =
      static_cast<std::uint64_t>(n[1]) * sizeof(Sequence) +
      static_cast<std::uint64_t>(n[2]) * sizeof(Tuple) +
      static_cast<std::uint64_t>(n[3]) * sizeof(Frame) +
      static_cast<std::uint64_t>(n[4]) * (sizeof(ObjectSample) + patch * patch);
  if (need > r.remaining()) throw bad("counts larger than the file can hold (truncated file)");
  for (std::uint32_t i = 0; i < n[0]; ++i) ds.task_names.push_back(r.str(256));
  r.section_end();
  ds.sequences.resize(n[1]);
  r.bytes(ds.sequences.data(), n[1] * sizeof(Sequence));
  r.section_end();
  ds.tuples.resize(n[2]);
  r.bytes(ds.tuples.data(), n[2] * sizeof(Tuple));
  r.section_end();
  ds.frames.resize(n[3]);
  r.bytes(ds.frames.data(), n[3] * sizeof(Frame));
  r.section_end();
  ds.objects.resize(n[4]);
  r.bytes(ds.objects.data(), n[4] * sizeof(ObjectSample));
  r.section_end();
  ds.patches.resize(static_cast<std::size_t>(n[4]) * patch * patch);
  r.bytes(ds.patches.data(), ds.patches.size());
  r.section_end();
  r.expect_end();
  // checksums prove integrity, not validity: every index and label is checked here, so
  // consumers never check them again
  for (std::size_t k = 0; k < ds.sequences.size(); ++k) {
    const Sequence& s = ds.sequences[k];
    if (s.task >= n[0] || s.kind >= kNumTaskKinds || s.first_tuple > n[2] ||
        s.num_tuples > n[2] - s.first_tuple || s.kitchen >= kitchen::kNumTasks || s.success > 1)
      throw bad(("sequence " + std::to_string(k) + " out of range").c_str());
  }
  for (std::size_t k = 0; k < ds.tuples.size(); ++k) {
    const Tuple& t = ds.tuples[k];
    if (t.before >= n[3] || t.after >= n[3] || (t.sequence != kNoSequence && t.sequence >= n[1]))
      throw bad(
          ("tuple " + std::to_string(k) + " refers to a frame or sequence out of range").c_str());
    if (t.action >= kitchen::kNumActionTypes || t.target >= kitchen::kMaxVisible || t.ok > 1 ||
        t.source > 1)
      throw bad(("tuple " + std::to_string(k) + ": action out of range").c_str());
  }
  for (std::size_t k = 0; k < ds.frames.size(); ++k) {
    const Frame& f = ds.frames[k];
    if (f.first_object > n[4] || f.num_objects > n[4] - f.first_object ||
        f.kitchen >= kitchen::kNumTasks || f.source > 1)
      throw bad(("frame " + std::to_string(k) + " out of range").c_str());
  }
  for (std::size_t k = 0; k < ds.objects.size(); ++k) {
    const ObjectSample& o = ds.objects[k];
    if (o.object_id >= kitchen::kMaxObjects)
      throw bad(("object " + std::to_string(k) + ": object id out of range").c_str());
    if (o.category >= kNumCategories || o.props >= (1u << kNumProperties) ||
        o.contain >= (1u << kNumContainment))
      throw bad(("object " + std::to_string(k) + ": label out of range").c_str());
  }
  return ds;
}

}  // namespace agent
