// Replay, field-level divergence reports and trace diffs (see replay.h).
#include "kitchen/replay.h"

#include <cstdio>
#include <cstring>
#include <string>

#include "engine/fingerprint.h"
#include "kitchen/step.h"

namespace kitchen {
namespace {

// ---- value formatting, one overload per field type ----
std::string fmt(float v) {
  char b[48];
  std::snprintf(b, sizeof b, "%a", static_cast<double>(v));
  return b;
}
std::string fmt(std::uint8_t v) {
  return std::to_string(v);
}
std::string fmt(std::int8_t v) {
  return std::to_string(v);
}
std::string fmt(std::uint16_t v) {
  return std::to_string(v);
}
std::string fmt(std::uint32_t v) {
  return std::to_string(v);
}
std::string fmt(ObjectType v) {
  return std::string(type_name(v)) + "(" + std::to_string(static_cast<int>(v)) + ")";
}
std::string fmt(const engine::Vec3& v) {
  return "(" + fmt(v.x) + ", " + fmt(v.y) + ", " + fmt(v.z) + ")";
}
std::string fmt(const engine::Quat& q) {
  return "(" + fmt(q.w) + ", " + fmt(q.x) + ", " + fmt(q.y) + ", " + fmt(q.z) + ")";
}
std::string fmt(const engine::Pose& p) {
  return "{p " + fmt(p.p) + " q " + fmt(p.q) + "}";
}
std::string fmt(const engine::Aabb& a) {
  return "{lo " + fmt(a.lo) + " hi " + fmt(a.hi) + "}";
}
std::string fmt(const engine::Rng& r) {
  std::string s = "{";
  for (int i = 0; i < 4; ++i) s += (i ? " " : "") + engine::hex64(r.s[i]);
  return s + "}";
}
std::string fmt(const VisibleList& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? " " : "") + std::to_string(v[i]);
  return s + "]";
}

std::string action_text(Action a) {
  static const char* const kNames[kNumActionTypes] = {
      "MoveAhead",   "MoveBack",   "MoveRight", "MoveLeft", "LookUp", "LookDown",
      "RotateRight", "RotateLeft", "Pickup",    "Put",      "Open",   "Close",
      "ToggleOn",    "ToggleOff",  "Slice",     "Fill"};
  std::string s = a.type < kNumActionTypes ? kNames[a.type] : "type" + std::to_string(a.type);
  if (a.type >= kNumNavActions) s += " target " + std::to_string(a.target);
  return s;
}

std::string hex(std::uint64_t v) {
  return "0x" + engine::hex64(v);
}

}  // namespace

std::string field_value(const Data& d, const char* field, int index) {
#define LK_X(name, T)                                                      \
  if (std::strcmp(field, #name) == 0 && index >= 0 && index < kMaxObjects) \
    return fmt(d.name[index]);
  LK_OBJECT_FIELDS(LK_X)
#undef LK_X
#define LK_X(name, T) \
  if (std::strcmp(field, #name) == 0) return fmt(d.name);
  LK_SCALAR_FIELDS(LK_X)
#undef LK_X
  return "?";
}

std::string field_report(const Data& expected, const Data& got, int max_lines) {
  struct Ctx {
    const Data* e;
    const Data* g;
    int max, lines = 0;
    std::string out;
  } c{&expected, &got, max_lines, 0, {}};
  const int n = diff_fields(expected, got, [&c](const char* field, int index) {
    if (c.lines++ >= c.max) return;
    std::string name = field;
    if (index >= 0) name += "[" + std::to_string(index) + "]";
    c.out += "  " + name + ": expected " + field_value(*c.e, field, index) + "  got " +
             field_value(*c.g, field, index) + "\n";
  });
  if (n > max_lines) c.out += "  ... " + std::to_string(n - max_lines) + " more\n";
  return c.out;
}

namespace {
std::string first_field_name(const Data& a, const Data& b) {
  char buf[64];
  return first_difference(a, b, buf, sizeof buf);
}
}  // namespace

ReplayResult replay_trace(const Trace& t, const ReplayOptions& opt) {
  ReplayResult res;
  auto sim = make_trace_sim(t.header);
  Data ref;
  clear(ref);
  const int n = static_cast<int>(t.steps.size());
  const int until = opt.until < 0 || opt.until > n ? n : opt.until;
  for (int k = 0; k <= until; ++k) {
    std::string what;
    if (k == 0) {
      sim_reset(*sim, t.header.seed);
      what = "reset(seed " + std::to_string(t.header.seed) + ")";
    } else {
      const TraceStep& s = t.steps[static_cast<std::size_t>(k - 1)];
      if ((s.flags & kStepReset) != 0) sim_reset(*sim, s.reset_seed);
      sim_step(*sim, s.action);
      what = action_text(s.action);
      if ((s.flags & kStepReset) != 0)
        what = "reset(seed " + std::to_string(s.reset_seed) + ") + " + what;
    }
    if (opt.after_step != nullptr) opt.after_step(opt.ctx, k, *sim);
    if (!apply_delta(t, static_cast<std::size_t>(k), ref))
      throw std::runtime_error("trace delta " + std::to_string(k) + " is malformed");
    const std::uint64_t want_d = k == 0 ? t.initial_data_hash : t.steps[k - 1].data_hash;
    const std::uint64_t want_o = k == 0 ? t.initial_obs_hash : t.steps[k - 1].obs_hash;
    const std::uint64_t got_d = hash(sim->d), got_o = sim_obs_hash(*sim);
    res.steps = k;
    if (got_d == want_d && got_o == want_o) continue;
    res.diverged = true;
    res.step = k;
    res.data_differs = got_d != want_d;
    res.obs_differs = got_o != want_o;
    res.num_fields = diff_fields(ref, sim->d, [](const char*, int) {});
    res.first_field = first_field_name(ref, sim->d);
    std::string r = "divergence at step " + std::to_string(k) + " (" + what + ")\n";
    if (res.data_differs)
      r += "  data hash: expected " + hex(want_d) + "  got " + hex(got_d) + "\n";
    if (res.obs_differs)
      r += "  observation hash: expected " + hex(want_o) + "  got " + hex(got_o) + "\n";
    r += std::to_string(res.num_fields) + " differing Data element(s):\n";
    r += field_report(ref, sim->d, 40);
    res.report = r;
    return res;
  }
  return res;
}

TraceDiff diff_traces(const Trace& a, const Trace& b) {
  TraceDiff out;
  const TraceHeader &ha = a.header, &hb = b.header;
  std::string h;
  if (ha.task != hb.task)
    h += std::string("  task: ") + task_slug(ha.task) + " vs " + task_slug(hb.task) + "\n";
  if (ha.seed != hb.seed)
    h += "  seed: " + std::to_string(ha.seed) + " vs " + std::to_string(hb.seed) + "\n";
  const KitchenConfig &ca = ha.cfg, &cb = hb.cfg;
  if (ca.visibility != cb.visibility || ca.layout != cb.layout || ca.max_steps != cb.max_steps ||
      ca.step_penalty != cb.step_penalty || ca.success_reward != cb.success_reward ||
      ca.end_on_success != cb.end_on_success || ha.patch_size != hb.patch_size ||
      ha.observe != hb.observe)
    h += "  kitchen config / observation settings differ\n";
  if (ha.policy != hb.policy || std::strcmp(ha.producer, hb.producer) != 0)
    h += std::string("  policy: ") + trace_policy_name(ha.policy) + " " + ha.producer + " vs " +
         trace_policy_name(hb.policy) + " " + hb.producer + "\n";
  if (ha.fingerprint != hb.fingerprint)
    h += "  build fingerprint: " + hex(ha.fingerprint) + " vs " + hex(hb.fingerprint) + "\n";
  out.header_differs = !h.empty();
  out.header_report = h;
  Data ra, rb;
  clear(ra);
  clear(rb);
  const std::size_t n = std::min(a.steps.size(), b.steps.size());
  for (std::size_t k = 0; k <= n; ++k) {
    apply_delta(a, k, ra);
    apply_delta(b, k, rb);
    bool same;
    std::string what;
    if (k == 0) {
      same = a.initial_data_hash == b.initial_data_hash && a.initial_obs_hash == b.initial_obs_hash;
    } else {
      const TraceStep &sa = a.steps[k - 1], &sb = b.steps[k - 1];
      const bool act = sa.action.type == sb.action.type && sa.action.target == sb.action.target &&
                       sa.flags == sb.flags && sa.reset_seed == sb.reset_seed;
      same = act && sa.data_hash == sb.data_hash && sa.obs_hash == sb.obs_hash;
      if (!act)
        what = "  action: " + action_text(sa.action) + " vs " + action_text(sb.action) + "\n";
      if (sa.obs_hash != sb.obs_hash)
        what += "  observation hash: " + hex(sa.obs_hash) + " vs " + hex(sb.obs_hash) + "\n";
    }
    if (same) continue;
    out.differs = true;
    out.step = static_cast<int>(k);
    const int nf = diff_fields(ra, rb, [](const char*, int) {});
    out.first_field = first_field_name(ra, rb);
    out.report = "first difference at step " + std::to_string(k) + "\n" + what +
                 std::to_string(nf) + " differing Data element(s) (A = expected, B = got):\n" +
                 field_report(ra, rb, 40);
    return out;
  }
  if (a.steps.size() != b.steps.size()) {
    out.differs = true;
    out.step = static_cast<int>(n + 1);
    out.report = "identical for " + std::to_string(n) + " steps, then one trace ends (" +
                 std::to_string(a.steps.size()) + " vs " + std::to_string(b.steps.size()) +
                 " steps)\n";
  }
  return out;
}

EpisodeReplay replay_actions(const TraceHeader& h, std::uint64_t seed, const Action* actions,
                             std::size_t count, std::uint64_t final_hash,
                             const ReplayOptions& opt) {
  EpisodeReplay out;
  auto sim = make_trace_sim(h);
  sim_reset(*sim, seed);
  if (opt.after_step != nullptr) opt.after_step(opt.ctx, 0, *sim);
  for (std::size_t k = 0; k < count; ++k) {
    if (opt.until >= 0 && static_cast<int>(k) >= opt.until) break;
    sim_step(*sim, actions[k]);
    out.steps = static_cast<int>(k + 1);
    if (opt.after_step != nullptr) opt.after_step(opt.ctx, out.steps, *sim);
  }
  out.final_hash = hash(sim->d);
  out.match = out.final_hash == final_hash;
  out.success = sim->d.success != 0;
  return out;
}

}  // namespace kitchen
