// Where exploring episodes get to on their task: for every interaction stage of the task's
// script (kitchen/tasks.h, the paper's key semantic actions) how often its target was
// within reach, listed, passed the bounding-box visibility test, how often the stage's
// interaction would have succeeded, and how often it was done; plus how dense the
// observation is (visible objects and available actions per frame).
//
//   agent::ExploreStats s;
//   agent::explore_stats_init(s, m);
//   // per episode:
//   agent::explore_frame(s, m, d);               // before each action, on what the agent sees
//   r = kitchen::step(m, d, a); ...               // (agent::env_step)
//   agent::explore_action(s, m, d, a, target, r); // target: the object id acted on, or -1
//   agent::explore_episode_end(s, success);
//   engine::Json j = agent::explore_stats_json(s, m);   // `loadkit bench explore --json`
//   std::string t = agent::explore_stages_text(s);       // one line per stage
//
// Played by the epsilon = 1 policy in `loadkit bench explore --stages`, by a checkpoint's
// epsilon-greedy policy in `loadkit eval --stages` (where a trained agent's episodes stop).
//
// A measurement, not a hot path: explore_frame tests each stage's interaction on a copy of
// Data (step() on the copy) and the box test with kitchen::refresh_visible_geometric on a
// copy. It never allocates and never changes d.
#pragma once

#include <cstdint>
#include <string>

#include "engine/json.h"
#include "kitchen/action.h"
#include "kitchen/data.h"
#include "kitchen/model.h"
#include "kitchen/tasks.h"

namespace agent {

// Per interaction stage of the script (wait stages are left out).
struct StageCounts {
  kitchen::ActionType action;
  kitchen::ScriptTarget target;
  kitchen::ObjectType type;          // for ScriptTarget::Type
  long frames_reachable = 0;         // a target object is active, not held, eye distance <= 1.5 m
  long frames_listed = 0;            // a target object is in d.visible (what the agent can target)
  long frames_reachable_listed = 0;  // ... and listed
  long frames_reachable_box = 0;     // ... and passes the bounding-box test (geometric mode)
  long frames_legal = 0;             // the stage's interaction on a listed target would succeed
  long episodes_reachable = 0, episodes_listed = 0, episodes_legal = 0;
  long episodes_done = 0;           // the interaction succeeded on a target at least once
  long episodes_done_in_order = 0;  // ... after every earlier stage had been done
  long done = 0;                    // successful stage interactions, all episodes
  // this episode's flags (reset by explore_episode_end)
  bool ep_reachable = false, ep_listed = false, ep_legal = false, ep_done = false;
  bool ep_done_in_order = false;
};

// Interaction stages per script: kitchen::kMaxScriptSteps bounds them.
inline constexpr int kMaxExploreStages = kitchen::kMaxScriptSteps;

struct ExploreStats {
  StageCounts stages[kMaxExploreStages];
  int num_stages = 0;
  bool stage_tests = true;  // false: only the per-frame and per-action counts (cheap)
  long episodes = 0, successes = 0, frames = 0;
  long visible_sum = 0;  // sum over frames of d.visible.size()
  long actions_sum = 0;  // sum over frames of the available actions, 8 + 8 x visible
  long attempts[kitchen::kNumActionTypes] = {};
  long ok[kitchen::kNumActionTypes] = {};
};

// stage_tests = false leaves the stage frame counts at 0 (explore_frame then costs nothing).
void explore_stats_init(ExploreStats& s, const kitchen::Model& m, bool stage_tests = true);
// True when object id is a target of the stage (Type: any object of the type; the named
// objects; KnobUnderPot: the knob of the burner the pot rests on now).
bool stage_target(const kitchen::Model& m, const kitchen::Data& d, const StageCounts& st, int id);
// "Pickup Knife", "ToggleOn KnobUnderPot": the action and the script's target.
std::string explore_stage_name(const StageCounts& st);
void explore_frame(ExploreStats& s, const kitchen::Model& m, const kitchen::Data& d);
// The object an action is aimed at: d.visible[a.target] for an interaction on a listed
// slot, else -1 (navigation, or a slot past the list). Call it before the step.
int explore_target(const kitchen::Data& d, kitchen::Action a);
// `d` is the state after the step; `target_id` the object the interaction was aimed at
// (explore_target before the step).
void explore_action(ExploreStats& s, const kitchen::Model& m, const kitchen::Data& d,
                    kitchen::Action a, int target_id, const kitchen::StepResult& r);
void explore_episode_end(ExploreStats& s, bool success);
// {"frames", "mean_visible", "mean_actions", "stages": [...], "interactions": {...}};
// stage frame and episode figures are fractions of all frames / episodes.
engine::Json explore_stats_json(const ExploreStats& s);
// One line per stage: the episodes in which its target was within reach, its interaction
// possible, done, done in order; the frames in which its target was reachable, reachable
// and listed, reachable and box-visible, its interaction possible.
std::string explore_stages_text(const ExploreStats& s);

}  // namespace agent
