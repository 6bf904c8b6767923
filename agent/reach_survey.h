// Whether the agent can see what it can reach: for every interaction stage of a task's
// script, over every pose of the agent (walkable cell x 4 yaws x 5 pitches, nothing held,
// the world as reset), how often a target of the stage is within the 1.5 m reach, on
// screen, and listed by each visibility test (rendered pixel count, the rendered pixel
// bounding box, the projected 3D bounds), and how many navigation steps separate each of
// the 81 spawns from the nearest pose where the target is reachable and listed.
//
//   kitchen::Model m = kitchen::build_model(task, {});
//   agent::ReachSurvey s = agent::reach_survey(m);     // renders every pose once
//   engine::Json j = agent::reach_survey_json(s);      // `loadkit bench reach --json`
//
// A measurement (renders ~5,000 frames), not a hot path.
#pragma once

#include <cstdint>

#include "agent/explore_stats.h"
#include "engine/json.h"
#include "kitchen/model.h"

namespace agent {

struct ReachStage {
  StageCounts stage;             // action and target (counts unused)
  long poses_reachable = 0;      // a target within kMaxInteractDist of the eye
  long poses_on_screen = 0;      // ... and at least one rendered pixel
  long poses_pixels = 0;         // ... and > kMinVisiblePixels pixels (how agents see)
  long poses_pixel_bbox = 0;     // ... and its pixels' bounding box > kMinVisiblePixels
  long poses_bounds = 0;         // ... and the projected-bounds test (Visibility::Geometric)
  std::uint32_t max_pixels = 0;  // most pixels of a target at a reachable pose
  int cells_reachable = 0, cells_pixels = 0;  // cells with such a pose
  // navigation steps from each spawn (facing North, level) to the nearest pose where a
  // target is reachable and > 50 pixels; -1 when there is none
  double mean_nav_steps = -1;
  int max_nav_steps = -1;
};

struct ReachSurvey {
  ReachStage stages[kMaxExploreStages];
  int num_stages = 0;
  long poses = 0;  // walkable cells x 4 x 5
};

ReachSurvey reach_survey(const kitchen::Model& m);
engine::Json reach_survey_json(const ReachSurvey& s);

}  // namespace agent
