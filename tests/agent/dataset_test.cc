// agent/dataset: determinism, counts, labels that follow the actions, the file format.
#include "agent/dataset.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdio>
#include <cstring>
#include <string>

#include "agent/serialize.h"
#include "kitchen/action.h"
#include "kitchen/model.h"
#include "kitchen/rules.h"
#include "tests/agent/sealed_sections.h"

namespace agent {
namespace {

DatasetConfig small_config() {
  DatasetConfig c;
  c.seed = 5;
  c.kitchens = 2;  // slice-bread and slice-lettuce-tomato
  c.random_samples = 40;
  c.stride = 5;  // every 5th manifestation: all seven kinds, ~60 sequences
  return c;
}

const Dataset& small() {
  static const Dataset ds = build_dataset(small_config());
  return ds;
}

std::string tmp_path(const char* name) {
  return std::string(LOADKIT_BINARY_DIR) + "/tests/" + name;
}

// What load_dataset says of `bytes` written to the test file `name`: its FormatError's
// message, or "accepted".
std::string load_refusal(const char* name, const std::string& bytes) {
  const std::string path = tmp_path(name);
  agent_test::write_bytes(path, bytes);
  try {
    load_dataset(path);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(Dataset, DeterministicFromItsSeed) {
  const Dataset again = build_dataset(small_config());
  EXPECT_EQ(hash_dataset(again), hash_dataset(small()));
  DatasetConfig other = small_config();
  other.seed = 6;
  EXPECT_NE(hash_dataset(build_dataset(other)), hash_dataset(small()));
}

TEST(Dataset, CountsAndIndicesAreConsistent) {
  const Dataset& ds = small();
  const DatasetCounts k = counts(ds);
  EXPECT_GT(k.sequences, 40);
  int kinds[kNumTaskKinds] = {};
  for (const Sequence& s : ds.sequences) ++kinds[s.kind];
  for (int i = 0; i < kNumTaskKinds; ++i)
    EXPECT_GT(kinds[i], 0) << task_kind_name(static_cast<TaskKind>(i));
  EXPECT_EQ(k.random_samples, 40);
  EXPECT_GT(k.successful_sequences, 0);
  EXPECT_LT(k.successful_sequences, k.sequences);  // failures are kept too
  EXPECT_GT(k.scripted_tuples, k.sequences / 2);
  EXPECT_EQ(static_cast<std::size_t>(k.scripted_tuples + k.random_samples), ds.tuples.size());
  EXPECT_EQ(ds.patches.size(), ds.objects.size() * 32 * 32);
  std::uint32_t next = 0;
  for (const Frame& f : ds.frames) {  // frames own consecutive object ranges
    EXPECT_EQ(f.first_object, next);
    next += f.num_objects;
  }
  EXPECT_EQ(next, ds.objects.size());
  for (const Tuple& t : ds.tuples) {
    ASSERT_LT(t.before, ds.frames.size());
    ASSERT_LT(t.after, ds.frames.size());
    EXPECT_NE(t.before, t.after);
    if (t.source == static_cast<std::uint8_t>(Source::Random)) {
      EXPECT_EQ(t.sequence, kNoSequence);
      EXPECT_GE(t.action, 8);  // random samples are interactions
    }
  }
  for (const Sequence& s : ds.sequences) {
    ASSERT_LT(s.task, ds.task_names.size());
    for (std::uint32_t i = s.first_tuple; i < s.first_tuple + s.num_tuples; ++i)
      EXPECT_EQ(ds.tuples[i].sequence, static_cast<std::uint32_t>(&s - ds.sequences.data()));
    // a successful sequence has only successful interactions
    if (s.success)
      for (std::uint32_t i = s.first_tuple; i < s.first_tuple + s.num_tuples; ++i)
        if (ds.tuples[i].action >= 8) {
          EXPECT_EQ(ds.tuples[i].ok, 1);
        }
  }
  for (std::size_t i = 1; i < ds.task_names.size(); ++i)
    EXPECT_LT(ds.task_names[i - 1], ds.task_names[i]);  // sorted and unique
}

TEST(Dataset, LabelsFollowTheActions) {
  // In every successful "open X" sequence X is closed before and open after.
  const Dataset& ds = small();
  int checked = 0;
  for (const Sequence& s : ds.sequences) {
    if (s.kind != static_cast<std::uint8_t>(TaskKind::Open) || !s.success) continue;
    const Tuple& t = ds.tuples[s.first_tuple + s.num_tuples - 1];
    const Frame& before = ds.frames[t.before];
    ASSERT_LT(t.target, before.num_objects);
    const ObjectSample& x = ds.objects[before.first_object + t.target];
    EXPECT_EQ(x.props & 1u, 0u) << ds.task_names[s.task];
    const Frame& after = ds.frames[t.after];
    bool found = false;
    for (int k = 0; k < after.num_objects; ++k) {
      const ObjectSample& y = ds.objects[after.first_object + k];
      if (y.object_id != x.object_id) continue;
      found = true;
      EXPECT_EQ(y.props & 1u, 1u) << ds.task_names[s.task];
      EXPECT_EQ(y.category, x.category);
    }
    EXPECT_TRUE(found);
    ++checked;
  }
  EXPECT_GT(checked, 0);
  // the six properties and both relations all occur somewhere
  unsigned props = 0, contain = 0;
  for (const ObjectSample& o : ds.objects) {
    props |= o.props;
    contain |= o.contain;
  }
  EXPECT_EQ(contain, 3u);
  EXPECT_NE(props & 1u, 0u);  // open
  EXPECT_NE(props & 8u, 0u);  // sliced
}

TEST(Dataset, SaveLoadRoundTripAndBadFiles) {
  const std::string path = tmp_path("dataset_roundtrip.lkds");
  save_dataset(path, small());
  EXPECT_EQ(hash_dataset(load_dataset(path)), hash_dataset(small()));
  EXPECT_EQ(std::fopen((path + ".tmp").c_str(), "rb"), nullptr);  // renamed away
  // read the bytes, then write damaged copies
  std::FILE* f = std::fopen(path.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  std::string bytes;
  char buf[1 << 16];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) bytes.append(buf, n);
  std::fclose(f);
  const auto write = [&](const std::string& p, const std::string& b) {
    std::FILE* g = std::fopen(p.c_str(), "wb");
    std::fwrite(b.data(), 1, b.size(), g);
    std::fclose(g);
  };
  const std::string bad = tmp_path("dataset_bad.lkds");
  write(bad, bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(load_dataset(bad), FormatError);
  std::string flipped = bytes;
  flipped[flipped.size() - 100] ^= 0x20;  // inside the patch section
  write(bad, flipped);
  EXPECT_THROW(load_dataset(bad), FormatError);
  std::string magic = bytes;
  magic[0] = 'X';
  write(bad, magic);
  EXPECT_THROW(load_dataset(bad), FormatError);
  std::string version = bytes;
  version[4] = 9;
  write(bad, version);
  EXPECT_THROW(load_dataset(bad), FormatError);
  EXPECT_THROW(load_dataset(tmp_path("no_such_dataset.lkds")), FormatError);
}

// Checksums prove integrity, not validity: with every section checksum recomputed, an
// object id or a tuple action out of range is still refused, and so are bytes after the
// last section (the reader used to accept all three).
TEST(Dataset, DamageBehindTheChecksumsIsRefused) {
  const std::string path = tmp_path("dataset_sealed.lkds");
  save_dataset(path, small());
  const std::string good = agent_test::read_bytes(path);
  const std::vector<std::size_t> ends = agent_test::section_ends(good);
  ASSERT_EQ(ends.size(), 7u);  // header, names, sequences, tuples, frames, objects, patches
  const auto refusal = [](const std::string& bytes) {
    return load_refusal("dataset_sealed_bad.lkds", bytes);
  };
  EXPECT_NE(refusal(good + "xyz").find("trailing bytes"), std::string::npos);
  std::string id = good;
  const std::uint16_t big_id = 999;  // kitchen::kMaxObjects is 80
  std::memcpy(&id[agent_test::section_begin(ends, 5)], &big_id, 2);
  agent_test::reseal(id, ends);
  EXPECT_NE(refusal(id).find("object 0: object id out of range"), std::string::npos) << refusal(id);
  std::string action = good;
  action[agent_test::section_begin(ends, 3) + offsetof(Tuple, action)] = static_cast<char>(200);
  agent_test::reseal(action, ends);
  EXPECT_NE(refusal(action).find("tuple 0: action out of range"), std::string::npos)
      << refusal(action);
  std::string target = good;
  target[agent_test::section_begin(ends, 3) + offsetof(Tuple, target)] = 40;
  agent_test::reseal(target, ends);
  EXPECT_NE(refusal(target).find("action out of range"), std::string::npos);
  // a count larger than the file is refused before anything is allocated for it
  std::string count = good;
  const std::uint32_t huge = 4u << 20;
  std::memcpy(&count[ends[0] - 4], &huge, 4);  // the object count ends the header
  agent_test::reseal(count, ends);
  EXPECT_NE(refusal(count).find("object count"), std::string::npos) << refusal(count);
  EXPECT_EQ(refusal(good), "accepted");
}

TEST(Dataset, BadConfigThrows) {
  DatasetConfig c = small_config();
  c.patch_size = 48;
  EXPECT_THROW(build_dataset(c), std::invalid_argument);
  c = small_config();
  c.kitchens = 9;
  EXPECT_THROW(build_dataset(c), std::invalid_argument);
  c = small_config();
  c.first_kitchen = 7;  // kitchens 7 and 8: there is no 8
  EXPECT_THROW(build_dataset(c), std::invalid_argument);
  c = small_config();
  c.layout = kitchen::kLatestLayout + 1;
  EXPECT_THROW(build_dataset(c), std::invalid_argument);
}

// The dataset is built in the layout it is asked for and records it: its file says which
// kitchen the probed encoders must have learned in. Version 1 files (no layout field yet)
// read as layout 1 with their hash unchanged.
TEST(Dataset, TheLayoutIsRecordedAndVersionOneReadsAsLayoutOne) {
  DatasetConfig c1 = small_config();
  c1.layout = kitchen::kFirstLayout;
  const Dataset first = build_dataset(c1);
  EXPECT_EQ(first.layout, kitchen::kFirstLayout);
  EXPECT_EQ(small().layout, kitchen::kLatestLayout);
  // other homes give other frames (the knife's home differs between the two layouts)
  EXPECT_NE(hash_dataset(first), hash_dataset(small()));
  const std::string path = tmp_path("dataset_layout.lkds");
  save_dataset(path, small());
  EXPECT_EQ(load_dataset(path).layout, kitchen::kLatestLayout);
  save_dataset(path, first);
  const std::string good = agent_test::read_bytes(path);
  const Dataset back = load_dataset(path);
  EXPECT_EQ(back.layout, kitchen::kFirstLayout);
  EXPECT_EQ(hash_dataset(back), hash_dataset(first));
  const std::vector<std::size_t> ends = agent_test::section_ends(good);
  const auto header = [&](std::uint32_t version, std::uint32_t layout) {
    std::string b = good;
    std::memcpy(&b[4], &version, 4);
    std::memcpy(&b[12], &layout, 4);
    agent_test::reseal(b, ends);
    return b;
  };
  const auto refusal = [](const std::string& bytes) {
    return load_refusal("dataset_layout_bad.lkds", bytes);
  };
  const std::string bad = tmp_path("dataset_layout_bad.lkds");
  agent_test::write_bytes(bad, header(1, 0));  // as a build before layouts wrote it
  const Dataset v1 = load_dataset(bad);
  EXPECT_EQ(v1.layout, kitchen::kFirstLayout);
  EXPECT_EQ(hash_dataset(v1), hash_dataset(first));
  EXPECT_NE(refusal(header(1, 2)).find("nonzero spare field"), std::string::npos);
  EXPECT_NE(refusal(header(kDatasetVersion, 3)).find("layout 3 does not exist"), std::string::npos)
      << refusal(header(kDatasetVersion, 3));
  EXPECT_NE(refusal(header(kDatasetVersion, 0)).find("layout 0 does not exist"), std::string::npos);
  EXPECT_NE(refusal(header(kDatasetVersion + 1, 1)).find("this build reads 1 to"),
            std::string::npos);
}

// cook-potato and fill-cup, where the cooked potato / the filled cup is the task predicate:
// the kitchens do not end the episode on success, so a cook sequence runs all its waits and
// the state after success is recorded in the frames that follow; then the sequence looks
// at its result (agent::kInspectSteps head waits; a closed heat source is opened first).
TEST(Dataset, TaskPredicateStatesAreSeenInTheFramesAfterSuccess) {
  DatasetConfig c;
  c.seed = 1;
  c.first_kitchen = static_cast<int>(kitchen::TaskId::CookPotato);
  c.kitchens = 2;  // cook-potato, fill-cup
  ASSERT_EQ(c.first_kitchen + 1, static_cast<int>(kitchen::TaskId::FillCup));
  c.random_samples = 0;
  const Dataset ds = build_dataset(c);
  for (const Frame& f : ds.frames) {
    EXPECT_GE(f.kitchen, c.first_kitchen);
    EXPECT_LT(f.kitchen, c.first_kitchen + c.kitchens);
  }
  const auto has = [&](std::uint32_t frame, int object_id, unsigned prop_bit) {
    const Frame& f = ds.frames[frame];
    for (int k = 0; k < f.num_objects; ++k) {
      const ObjectSample& o = ds.objects[f.first_object + k];
      if ((object_id < 0 || o.object_id == object_id) && (o.props & prop_bit)) return true;
    }
    return false;
  };
  constexpr unsigned kCooked = 1u << 2, kFilled = 1u << 4;
  int cooks = 0, fills = 0, cooked_then_waited = 0;
  for (const Sequence& s : ds.sequences) {
    if (!s.success) continue;
    const Tuple& last = ds.tuples[s.first_tuple + s.num_tuples - 1];
    if (s.kind == static_cast<std::uint8_t>(TaskKind::Cook)) {
      ++cooks;
      // every wait ran: cooking completes on the 4th (the toggle step heats too), which
      // ended the episode before end_on_success = false; then the inspection waits
      // (after the ToggleOn; an Open of a closed heat source may come between them)
      int waits = 0;
      for (std::uint32_t i = s.first_tuple + s.num_tuples; i-- > s.first_tuple;) {
        if (ds.tuples[i].action == static_cast<std::uint8_t>(kitchen::ActionType::ToggleOn)) break;
        waits += ds.tuples[i].action < kitchen::kNumNavActions ? 1 : 0;
      }
      EXPECT_EQ(waits, kitchen::kCookSteps + kInspectSteps) << ds.task_names[s.task];
      // the inspection stands next to the cooked object: it is in view
      cooked_then_waited += has(last.before, -1, kCooked) ? 1 : 0;
    }
    if (s.kind == static_cast<std::uint8_t>(TaskKind::Fill) && s.kitchen == c.first_kitchen + 1) {
      ++fills;
      std::uint32_t fill = s.first_tuple + s.num_tuples;
      for (std::uint32_t i = s.first_tuple; i < s.first_tuple + s.num_tuples; ++i)
        if (ds.tuples[i].action == static_cast<std::uint8_t>(kitchen::ActionType::Fill)) fill = i;
      ASSERT_LT(fill, s.first_tuple + s.num_tuples) << ds.task_names[s.task];
      const Tuple& t = ds.tuples[fill];
      const ObjectSample& x = ds.objects[ds.frames[t.before].first_object + t.target];
      EXPECT_FALSE(x.props & kFilled);
      // the fill and the inspection waits: the filled object is in every frame after
      EXPECT_EQ(s.first_tuple + s.num_tuples - fill, 1u + kInspectSteps);
      for (std::uint32_t i = fill; i < s.first_tuple + s.num_tuples; ++i)
        EXPECT_TRUE(has(ds.tuples[i].after, x.object_id, kFilled))
            << ds.task_names[s.task] << " tuple " << i - fill;
    }
  }
  EXPECT_GT(cooks, 0);
  EXPECT_GT(fills, 0);
  EXPECT_EQ(cooked_then_waited, cooks);
}

}  // namespace
}  // namespace agent
