// The interaction dataset's hash and its versioned file format (see dataset.h).
#include <sys/stat.h>

#include <string>
#include <vector>

#include "agent/dataset.h"  // what this file defines (with dataset.cc)
#include "agent/serialize.h"
#include "engine/hash.h"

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
//   header: u32 magic "LKDS", u32 version, u32 patch_size, u32 pad, u64 seed,
//           u32 counts[5] = task names, sequences, tuples, frames, objects
//   task names (u32 length + bytes each) | sequences | tuples | frames | objects | patches
// (the records are the structs of dataset.h, little-endian, as laid out in memory).
void save_dataset(const std::string& path, const Dataset& ds) {
  Writer w;
  w.open(path);
  w.pod(kMagic);
  w.pod(kDatasetVersion);
  w.pod(static_cast<std::uint32_t>(ds.patch_size));
  w.pod(static_cast<std::uint32_t>(0));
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
  std::uint32_t magic = 0, version = 0, patch = 0, pad = 0;
  r.pod(&magic);
  if (magic != kMagic) throw bad("not a loadkit dataset (bad magic)");
  r.pod(&version);
  if (version != kDatasetVersion)
    throw bad(("dataset version " + std::to_string(version) + ", expected " +
               std::to_string(kDatasetVersion))
                  .c_str());
  r.pod(&patch);
  r.pod(&pad);
  Dataset ds;
  r.pod(&ds.seed);
  std::uint32_t n[5];
  r.bytes(n, sizeof n);
  r.section_end();
  if (patch != 32 && patch != 64) throw bad("bad patch size");
  ds.patch_size = static_cast<int>(patch);
  if (n[0] > kMaxTaskNames || n[4] > kMaxFileObjects || n[3] > kMaxFileObjects ||
      n[2] > kMaxFileObjects || n[1] > kMaxFileObjects)
    throw bad("counts out of range (malformed header)");
  // refuse a header promising more bytes than the file holds before allocating for it
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw bad("cannot stat");
  const std::uint64_t need =
      static_cast<std::uint64_t>(n[1]) * sizeof(Sequence) +
      static_cast<std::uint64_t>(n[2]) * sizeof(Tuple) +
      static_cast<std::uint64_t>(n[3]) * sizeof(Frame) +
      static_cast<std::uint64_t>(n[4]) * (sizeof(ObjectSample) + patch * patch);
  if (need > static_cast<std::uint64_t>(st.st_size)) throw bad("truncated file");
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
  // indices must be in range, so consumers never check them again
  for (const Sequence& s : ds.sequences)
    if (s.task >= n[0] || s.kind >= kNumTaskKinds || s.first_tuple > n[2] ||
        s.num_tuples > n[2] - s.first_tuple)
      throw bad("sequence out of range");
  for (const Tuple& t : ds.tuples)
    if (t.before >= n[3] || t.after >= n[3] || (t.sequence != kNoSequence && t.sequence >= n[1]))
      throw bad("tuple out of range");
  for (const Frame& f : ds.frames)
    if (f.first_object > n[4] || f.num_objects > n[4] - f.first_object)
      throw bad("frame out of range");
  for (const ObjectSample& o : ds.objects)
    if (o.category >= kNumCategories || o.props >= (1u << kNumProperties) ||
        o.contain >= (1u << kNumContainment))
      throw bad("label out of range");
  return ds;
}

}  // namespace agent
