// fuzz-libs: loadkit_kitchen loadkit_engine loadkit_arena
// Fuzzes kitchen::step with a task, a seed, an episode limit and any action sequence (all
// 256 type values, any target byte, so out-of-range types and targets too). After every
// step the kitchen invariants hold (docs/reliability.md "Invariants"), and a second run of
// the same input gives the same Data hash at every step.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "kitchen/catalog.h"
#include "kitchen/step.h"

namespace {

// Steps per input: past the paper's 500-step limit so truncation and EpisodeOver are hit;
// longer inputs are cut (libFuzzer's default max_len of 4096 bytes holds ~2000 actions).
constexpr int kMaxFuzzSteps = 600;

[[noreturn]] void fail(const char* what, int step, int id) {
  std::fprintf(stderr, "kitchen_step: invariant '%s' broken at step %d (object %d)\n", what, step,
               id);
  std::abort();
}

// The kitchen invariants (the same list as tests/kitchen/invariants_test.cc).
void check_invariants(const kitchen::Model& m, const kitchen::Data& d, int step) {
  using namespace kitchen;
  int held = 0, active = 0, expected_active = 0;
  for (int i = 0; i < m.num_objects; ++i) {
    const engine::Pose& p = d.pose[i];
    const float v[] = {p.p.x,
                       p.p.y,
                       p.p.z,
                       p.q.w,
                       p.q.x,
                       p.q.y,
                       p.q.z,
                       d.aabb[i].lo.x,
                       d.aabb[i].lo.y,
                       d.aabb[i].lo.z,
                       d.aabb[i].hi.x,
                       d.aabb[i].hi.y,
                       d.aabb[i].hi.z,
                       d.vel[i].x,
                       d.vel[i].y,
                       d.vel[i].z,
                       d.open_fraction[i]};
    for (float x : v)
      if (!std::isfinite(x)) fail("finite pose/bounds/velocity", step, i);
    if (d.active[i]) {
      ++active;
      if (std::fabs(p.p.x) > kRoomHalf + 0.1f || std::fabs(p.p.z) > kRoomHalf + 0.1f ||
          p.p.y < -0.1f || p.p.y > 2.6f)
        fail("inside the room", step, i);
    }
    if (d.open_fraction[i] < 0.0f || d.open_fraction[i] > 1.0f) fail("open fraction", step, i);
    held += d.held[i];
    if (m.objects[i].slice_of == kNone) ++expected_active;
    if (m.objects[i].slice_of != kNone && d.sliced[m.objects[i].slice_of]) ++expected_active;
    int q = d.parent[i], hops = 0;
    while (q != kNone && hops <= kMaxObjects) {
      if (q >= m.num_objects) fail("parent id in range", step, i);
      q = d.parent[q];
      ++hops;
    }
    if (hops > kMaxObjects) fail("acyclic containment", step, i);
  }
  if (held > 1) fail("at most one held object", step, -1);
  if ((held == 1) != (d.held_id != kNone)) fail("held_id agrees with held[]", step, -1);
  if (d.held_id != kNone && (d.held_id >= m.num_objects || !d.held[d.held_id]))
    fail("held_id valid", step, d.held_id);
  if (active != expected_active) fail("object conservation", step, -1);
  if (d.step_count > static_cast<std::uint32_t>(m.cfg.max_steps)) fail("step limit", step, -1);
  if (d.visible.size() > static_cast<std::size_t>(kMaxVisible)) fail("visible count", step, -1);
  for (std::size_t k = 0; k < d.visible.size(); ++k) {
    const int id = d.visible[k];
    if (id >= m.num_objects || !d.active[id] || !m.objects[id].interactable)
      fail("visible objects are active interactables", step, id);
  }
}

const kitchen::Model& model_for(int task, int max_steps) {
  // one model per task, built on first use; max_steps is the only per-input setting
  static std::unique_ptr<kitchen::Model> models[kitchen::kNumTasks];
  if (!models[task]) {
    models[task] = std::make_unique<kitchen::Model>(
        kitchen::build_model(static_cast<kitchen::TaskId>(task), kitchen::KitchenConfig{}));
  }
  models[task]->cfg.max_steps = max_steps;
  return *models[task];
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const int task = in.ConsumeIntegralInRange<int>(0, kitchen::kNumTasks - 1);
  const std::uint64_t seed = in.ConsumeIntegral<std::uint64_t>();
  const int max_steps = in.ConsumeIntegralInRange<int>(1, 500);
  kitchen::Action actions[kMaxFuzzSteps];
  int n = 0;
  while (n < kMaxFuzzSteps && in.remaining_bytes() >= 2) {
    actions[n].type = in.ConsumeIntegral<std::uint8_t>();
    actions[n].target = in.ConsumeIntegral<std::uint8_t>();
    ++n;
  }
  const kitchen::Model& m = model_for(task, max_steps);
  static kitchen::Data d;
  static std::uint64_t hashes[kMaxFuzzSteps + 1];
  for (int pass = 0; pass < 2; ++pass) {
    kitchen::reset(m, d, seed);
    check_invariants(m, d, 0);
    const std::uint64_t h0 = kitchen::hash(d);
    if (pass == 0) hashes[0] = h0;
    if (pass == 1 && hashes[0] != h0) fail("same hash on the second run", 0, -1);
    for (int k = 0; k < n; ++k) {
      const kitchen::StepResult r = kitchen::step(m, d, actions[k]);
      if (!std::isfinite(r.reward)) fail("finite reward", k + 1, -1);
      if (r.action_ok != (r.failure == kitchen::Failure::None)) fail("failure iff !ok", k + 1, -1);
      check_invariants(m, d, k + 1);
      const std::uint64_t h = kitchen::hash(d);
      if (pass == 0) hashes[k + 1] = h;
      if (pass == 1 && hashes[k + 1] != h) fail("same hash on the second run", k + 1, -1);
    }
  }
  return 0;
}
