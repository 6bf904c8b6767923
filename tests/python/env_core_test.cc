// The Python package's C++ kitchen: heap-free steps, exact snapshots, clear refusals.
#include "python/src/env_core.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "arena/alloc_counter.h"
#include "engine/hash.h"
#include "kitchen/step.h"

namespace python {
namespace {

struct Buffers {
  std::vector<std::uint8_t> ego = std::vector<std::uint8_t>(84 * 84);
  std::vector<std::uint8_t> patches = std::vector<std::uint8_t>(20 * 64 * 64);
  std::vector<std::int8_t> mask = std::vector<std::int8_t>(20),
                           amask = std::vector<std::int8_t>(kNumActions);
  std::vector<std::int16_t> boxes = std::vector<std::int16_t>(20 * 4);
  std::vector<float> loc = std::vector<float>(6), oracle = std::vector<float>(20 * 14);
  ObsOut out() {
    return {ego.data(), patches.data(), mask.data(), boxes.data(),
            loc.data(), oracle.data(),  amask.data()};
  }
};

// A fixed action sequence that visits navigation and interactions (some on absent objects).
int action_at(int k) {
  return (k * 37 + 11) % kNumActions < 40 ? (k * 37 + 11) % kNumActions : k % 8;
}

TEST(PythonEnvCore, StepAndWriteObsAllocateNothing) {
  EnvCore e;
  core_init(e, {kitchen::TaskId::CookPotato, 32, 500});
  Buffers b;
  core_reset(e, 3);
  for (int k = 0; k < 300; ++k) {  // warm-up: per-thread scratch is made on first use
    if (e.over) core_reset_next(e);
    core_step(e, action_at(k));
  }
  arena::AllocGuard guard;
  for (int k = 0; k < 600; ++k) {
    if (e.over) core_reset_next(e);
    core_step(e, action_at(k));
    write_obs(e, b.out());
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(PythonEnvCore, WriteObsZeroesAbsentSlotsAndMasksTheirActions) {
  EnvCore e;
  core_init(e, {kitchen::TaskId::FillCup, 32, 500});
  core_reset(e, 1);
  Buffers b;
  std::memset(b.patches.data(), 0xAB, b.patches.size());
  std::memset(b.oracle.data(), 0xAB, b.oracle.size() * sizeof(float));
  write_obs(e, b.out());
  const int n = e.obs->num_visible;
  ASSERT_LT(n, 20);
  for (int k = 0; k < 20; ++k) EXPECT_EQ(b.mask[k], k < n ? 1 : 0);
  for (std::size_t i = static_cast<std::size_t>(n) * 32 * 32; i < 20 * 32 * 32; ++i)
    ASSERT_EQ(b.patches[i], 0) << i;
  for (std::size_t i = static_cast<std::size_t>(n) * 14; i < 20 * 14; ++i)
    ASSERT_EQ(b.oracle[i], 0.0f);
  for (int a = 0; a < kNumActions; ++a) EXPECT_EQ(b.amask[a], a < 8 + 8 * n ? 1 : 0) << a;
}

TEST(PythonEnvCore, StateRoundTripContinuesBitIdentically) {
  EnvCore e;
  core_init(e, {kitchen::TaskId::ToastBread, 32, 500});
  core_reset(e, 9);
  for (int k = 0; k < 40; ++k) core_step(e, k % 8);
  const std::vector<std::uint8_t> s = get_state(e);
  std::vector<std::uint64_t> first;
  for (int k = 0; k < 60 && !e.over; ++k)
    core_step(e, action_at(k)), first.push_back(state_hash(e));
  EnvCore f;  // another env of the same task
  core_init(f, {kitchen::TaskId::ToastBread, 32, 500});
  set_state(f, s.data(), s.size());
  for (std::size_t k = 0; k < first.size(); ++k) {
    core_step(f, action_at(static_cast<int>(k)));
    ASSERT_EQ(state_hash(f), first[k]) << k;
  }
  EXPECT_EQ(std::memcmp(f.obs->ego, e.obs->ego, sizeof e.obs->ego), 0);
}

TEST(PythonEnvCore, RefusesStatesOfAnotherTaskOrDamagedBytes) {
  EnvCore a, b;
  core_init(a, {kitchen::TaskId::SliceBread, 32, 500});
  core_init(b, {kitchen::TaskId::FillCup, 32, 500});
  core_reset(a, 1);
  core_reset(b, 1);
  std::vector<std::uint8_t> s = get_state(a);
  EXPECT_THROW(set_state(b, s.data(), s.size()), StateError);
  s[100] ^= 1;
  EXPECT_THROW(set_state(a, s.data(), s.size()), StateError);
  EXPECT_THROW(set_state(a, s.data(), s.size() - 1), StateError);
}

// Bytes that pass the checksum (resealed here, as anyone can) but hold no kitchen state are
// refused in one line, and the environment keeps its state.
TEST(PythonEnvCore, ForgedStatesBehindTheChecksumAreRefused) {
  EnvCore e;
  core_init(e, {kitchen::TaskId::SliceBread, 32, 500});
  core_reset(e, 4);
  for (int k = 0; k < 20; ++k) core_step(e, action_at(k));
  const std::vector<std::uint8_t> good = get_state(e);
  constexpr std::size_t kHeader = 56;                            // env_core.cc: StateHeader
  constexpr std::uint64_t kStateHashSeed = 0x4C4B5354415445ull;  // env_core.cc: "LKSTATE"
  auto forged = [&](std::size_t offset, const void* value, std::size_t n) {
    std::vector<std::uint8_t> s = good;
    std::memcpy(s.data() + kHeader + offset, value, n);
    const std::uint64_t sum = engine::hash_bytes(s.data(), s.size() - 8, kStateHashSeed);
    std::memcpy(s.data() + s.size() - 8, &sum, 8);
    return s;
  };
  const std::uint16_t bad_parent = 300;
  const float nan = std::nanf("");
  const std::int8_t off_grid = 60;
  const std::uint8_t two = 2;
  // a visible list that is not the view's: the view lists one object fewer than the state
  auto d = std::make_unique<kitchen::Data>();
  std::memcpy(d.get(), good.data() + kHeader, sizeof(kitchen::Data));
  ASSERT_GT(d->visible.size(), 0u);
  kitchen::VisibleList fewer;
  for (std::size_t i = 1; i < d->visible.size(); ++i) fewer.push_back(d->visible[i]);
  std::vector<std::vector<std::uint8_t>> cases = {
      forged(offsetof(kitchen::Data, parent) + 2 * 3, &bad_parent, 2),
      forged(offsetof(kitchen::Data, pose) + sizeof(engine::Pose) * 4, &nan, 4),
      forged(offsetof(kitchen::Data, agent_ix), &off_grid, 1),
      forged(offsetof(kitchen::Data, held) + 5, &two, 1),
      forged(offsetof(kitchen::Data, visible), &fewer, sizeof fewer),
  };
  for (const std::vector<std::uint8_t>& s : cases) {
    try {
      set_state(e, s.data(), s.size());
      ADD_FAILURE() << "a forged state was accepted";
    } catch (const StateError& err) {
      EXPECT_NE(std::string(err.what()).find("no valid kitchen state"), std::string::npos)
          << err.what();
    }
    EXPECT_EQ(get_state(e), good);
  }
  // the header's reserved byte (after task, started, over) must stay 0
  std::vector<std::uint8_t> reserved = good;
  reserved[15] = 1;
  const std::uint64_t resum =
      engine::hash_bytes(reserved.data(), reserved.size() - 8, kStateHashSeed);
  std::memcpy(reserved.data() + reserved.size() - 8, &resum, 8);
  EXPECT_THROW(set_state(e, reserved.data(), reserved.size()), StateError);
  EXPECT_EQ(get_state(e), good);
  // the same bytes resealed unchanged are accepted
  const std::uint8_t same = good[kHeader];
  const std::vector<std::uint8_t> resealed = forged(0, &same, 1);
  EXPECT_EQ(resealed, good);
  set_state(e, resealed.data(), resealed.size());
}

TEST(PythonEnvCore, BadActionsAndOrderAreErrors) {
  EnvCore e;
  core_init(e, {kitchen::TaskId::SliceBread, 32, 3});
  EXPECT_THROW(core_step(e, 0), std::logic_error);  // before reset
  core_reset(e, 1);
  EXPECT_THROW(core_step(e, -1), std::out_of_range);
  EXPECT_THROW(core_step(e, kNumActions), std::out_of_range);
  for (int k = 0; k < 3; ++k) core_step(e, 6);
  EXPECT_TRUE(e.over);  // truncated at max_steps = 3
  EXPECT_THROW(core_step(e, 6), std::logic_error);
  EXPECT_THROW(core_init(e, {kitchen::TaskId::SliceBread, 48, 500}), std::invalid_argument);
}

}  // namespace
}  // namespace python
