// Per-stage counts of exploring episodes (agent/explore_stats.h).
#include "agent/explore_stats.h"

#include <cstdio>
#include <string>

#include "kitchen/catalog.h"
#include "kitchen/step.h"
#include "kitchen/visibility.h"

namespace agent {

namespace {

using kitchen::ScriptTarget;

const char* target_name(const StageCounts& st) {
  switch (st.target) {
    case ScriptTarget::Type:
      return kitchen::type_name(st.type);
    case ScriptTarget::Pot:
      return "Pot";
    case ScriptTarget::Plate:
      return "Plate";
    case ScriptTarget::SinkBasin:
      return "SinkBasin";
    case ScriptTarget::Toaster:
      return "Toaster";
    case ScriptTarget::DiningTable:
      return "DiningTable";
    case ScriptTarget::KnobUnderPot:
      return "KnobUnderPot";
  }
  return "?";
}

bool listed(const kitchen::Data& d, int id) {
  for (std::uint16_t v : d.visible)
    if (v == id) return true;
  return false;
}

double per(long a, long b) {
  return b ? static_cast<double>(a) / static_cast<double>(b) : 0.0;
}

}  // namespace

void explore_stats_init(ExploreStats& s, const kitchen::Model& m, bool stage_tests) {
  s = ExploreStats{};
  s.stage_tests = stage_tests;
  const kitchen::TaskScript& script = kitchen::task_def(m.task).script;
  for (int k = 0; k < script.count; ++k) {
    const kitchen::ScriptStep& step = script.steps[k];
    if (step.wait) continue;
    StageCounts& st = s.stages[s.num_stages++];
    st.action = step.action;
    st.target = step.target;
    st.type = step.type;
  }
}

bool stage_target(const kitchen::Model& m, const kitchen::Data& d, const StageCounts& st, int id) {
  if (id < 0 || id >= m.num_objects || !d.active[id]) return false;
  switch (st.target) {
    case ScriptTarget::Type:
      return d.type[id] == st.type;
    case ScriptTarget::Pot:
      return id == m.pot;
    case ScriptTarget::Plate:
      return id == m.plate;
    case ScriptTarget::SinkBasin:
      return id == m.sink_basin;
    case ScriptTarget::Toaster:
      return id == m.toaster;
    case ScriptTarget::DiningTable:
      return id == m.dining_table;
    case ScriptTarget::KnobUnderPot: {
      if (m.pot == kitchen::kNone) return false;
      const int burner = d.parent[m.pot];
      if (burner == kitchen::kNone || d.type[burner] != kitchen::ObjectType::StoveBurner)
        return false;
      return id == m.objects[burner].link;
    }
  }
  return false;
}

std::string explore_stage_name(const StageCounts& st) {
  return std::string(kitchen::action_type_name(static_cast<std::uint8_t>(st.action))) + " " +
         target_name(st);
}

void explore_frame(ExploreStats& s, const kitchen::Model& m, const kitchen::Data& d) {
  ++s.frames;
  const int n = static_cast<int>(d.visible.size());
  s.visible_sum += n;
  s.actions_sum += kitchen::kNumNavActions + kitchen::kNumInteractions * n;
  if (!s.stage_tests) return;
  // the bounding-box test on a copy (kitchen/visibility.h), for the reachable targets
  kitchen::Data box = d;
  kitchen::refresh_visible_geometric(m, box);
  for (int k = 0; k < s.num_stages; ++k) {
    StageCounts& st = s.stages[k];
    bool reach = false, reach_listed = false, reach_box = false, any_listed = false;
    for (int i = 0; i < m.num_objects; ++i) {
      if (!m.objects[i].interactable || d.held[i] || !stage_target(m, d, st, i)) continue;
      const bool l = listed(d, i);
      any_listed |= l;
      if (kitchen::eye_distance(m, d, i) > kitchen::kMaxInteractDist) continue;
      reach = true;
      reach_listed |= l;
      reach_box |= listed(box, i);
    }
    // would the stage's interaction succeed on a listed target now?
    bool legal = false;
    for (int v = 0; v < n && !legal && reach_listed; ++v) {
      if (!stage_target(m, d, st, d.visible[v])) continue;
      kitchen::Data probe = d;
      legal = kitchen::step(m, probe, kitchen::make_action(st.action, v)).action_ok;
    }
    st.frames_reachable += reach;
    st.frames_listed += any_listed;
    st.frames_reachable_listed += reach_listed;
    st.frames_reachable_box += reach_box;
    st.frames_legal += legal;
    st.ep_reachable |= reach;
    st.ep_listed |= any_listed;
    st.ep_legal |= legal;
  }
}

int explore_target(const kitchen::Data& d, kitchen::Action a) {
  return !kitchen::is_navigation(a.type) && static_cast<std::size_t>(a.target) < d.visible.size()
             ? d.visible[a.target]
             : -1;
}

void explore_action(ExploreStats& s, const kitchen::Model& m, const kitchen::Data& d,
                    kitchen::Action a, int target_id, const kitchen::StepResult& r) {
  if (a.type >= kitchen::kNumActionTypes) return;
  ++s.attempts[a.type];
  s.ok[a.type] += r.action_ok;
  if (!r.action_ok || kitchen::is_navigation(a.type)) return;
  bool earlier_done = true;
  for (int k = 0; k < s.num_stages; ++k) {
    StageCounts& st = s.stages[k];
    // after a Slice or Pickup the target still exists (end piece, held object)
    if (static_cast<std::uint8_t>(st.action) == a.type && stage_target(m, d, st, target_id)) {
      ++st.done;
      st.ep_done = true;
      st.ep_done_in_order |= earlier_done;
    }
    earlier_done = earlier_done && st.ep_done_in_order;
  }
}

void explore_episode_end(ExploreStats& s, bool success) {
  ++s.episodes;
  s.successes += success;
  for (int k = 0; k < s.num_stages; ++k) {
    StageCounts& st = s.stages[k];
    st.episodes_reachable += st.ep_reachable;
    st.episodes_listed += st.ep_listed;
    st.episodes_legal += st.ep_legal;
    st.episodes_done += st.ep_done;
    st.episodes_done_in_order += st.ep_done_in_order;
    st.ep_reachable = st.ep_listed = st.ep_legal = st.ep_done = st.ep_done_in_order = false;
  }
}

engine::Json explore_stats_json(const ExploreStats& s) {
  engine::Json j;
  j["frames"] = s.frames;
  j["mean_visible"] = engine::decimals(per(s.visible_sum, s.frames), 2);
  j["mean_actions"] = engine::decimals(per(s.actions_sum, s.frames), 1);
  engine::Json stages = engine::Json::array();
  for (int k = 0; k < s.num_stages; ++k) {
    const StageCounts& st = s.stages[k];
    engine::Json g;
    g["stage"] = explore_stage_name(st);
    g["frames_listed"] = engine::decimals(per(st.frames_listed, s.frames), 4);
    g["frames_reachable"] = engine::decimals(per(st.frames_reachable, s.frames), 4);
    g["frames_reachable_listed"] = engine::decimals(per(st.frames_reachable_listed, s.frames), 4);
    g["frames_reachable_box"] = engine::decimals(per(st.frames_reachable_box, s.frames), 4);
    g["frames_legal"] = engine::decimals(per(st.frames_legal, s.frames), 5);
    g["episodes_listed"] = engine::decimals(per(st.episodes_listed, s.episodes), 4);
    g["episodes_reachable"] = engine::decimals(per(st.episodes_reachable, s.episodes), 4);
    g["episodes_legal"] = engine::decimals(per(st.episodes_legal, s.episodes), 4);
    g["episodes_done"] = engine::decimals(per(st.episodes_done, s.episodes), 4);
    g["episodes_done_in_order"] = engine::decimals(per(st.episodes_done_in_order, s.episodes), 4);
    g["done"] = st.done;
    stages.push_back(g);
  }
  j["stages"] = stages;
  engine::Json inter;
  for (int t = kitchen::kNumNavActions; t < kitchen::kNumActionTypes; ++t) {
    engine::Json x;
    x["attempts"] = s.attempts[t];
    x["ok"] = s.ok[t];
    inter[kitchen::action_type_name(static_cast<std::uint8_t>(t))] = x;
  }
  j["interactions"] = inter;
  return j;
}

std::string explore_stages_text(const ExploreStats& s) {
  const engine::Json j = explore_stats_json(s);
  std::string out;
  char line[512];
  for (const engine::Json& g : j["stages"]) {
    std::snprintf(
        line, sizeof line,
        "  %-26s episodes: reachable %5.1f%%  possible %5.1f%%  done %5.1f%%  in order %5.1f%%; "
        "frames: reachable %.2f%%  reachable+listed %.2f%%  reachable+box %.2f%%  possible "
        "%.3f%%\n",
        g["stage"].get<std::string>().c_str(), 100 * g["episodes_reachable"].get<double>(),
        100 * g["episodes_legal"].get<double>(), 100 * g["episodes_done"].get<double>(),
        100 * g["episodes_done_in_order"].get<double>(), 100 * g["frames_reachable"].get<double>(),
        100 * g["frames_reachable_listed"].get<double>(),
        100 * g["frames_reachable_box"].get<double>(), 100 * g["frames_legal"].get<double>());
    out += line;
  }
  return out;
}

}  // namespace agent
