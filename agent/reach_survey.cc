// Reach and visibility over every agent pose (agent/reach_survey.h).
#include "agent/reach_survey.h"

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "kitchen/render.h"
#include "kitchen/step.h"
#include "kitchen/visibility.h"

namespace agent {

namespace {

constexpr int kYaws = 4;
constexpr int kStates = kitchen::kGridCells * kitchen::kGridCells * kYaws * kitchen::kNumPitches;

int state_of(int ix, int iz, int yaw, int pitch) {
  return ((kitchen::cell_index(ix, iz)) * kYaws + yaw) * kitchen::kNumPitches + pitch;
}

bool listed(const kitchen::Data& d, int id) {
  for (std::uint16_t v : d.visible)
    if (v == id) return true;
  return false;
}

// Breadth-first navigation steps (the 8 navigation actions) from `start` to any good state.
int nav_steps(const kitchen::Model& m, const std::vector<char>& good, int start) {
  static constexpr int kAheadX[kYaws] = {0, 1, 0, -1}, kAheadZ[kYaws] = {1, 0, -1, 0};
  std::vector<int> dist(kStates, -1), queue;
  queue.reserve(kStates);
  dist[start] = 0;
  queue.push_back(start);
  for (std::size_t h = 0; h < queue.size(); ++h) {
    const int s = queue[h];
    if (good[s]) return dist[s];
    const int pitch = s % kitchen::kNumPitches, yaw = (s / kitchen::kNumPitches) % kYaws;
    const int cell = s / (kitchen::kNumPitches * kYaws);
    const int ix = cell / kitchen::kGridCells, iz = cell % kitchen::kGridCells;
    int next[8], n = 0;
    // moves: ahead, back, right, left (right of yaw y is the ahead of y + 1)
    const int dirs[4] = {yaw, (yaw + 2) % kYaws, (yaw + 1) % kYaws, (yaw + 3) % kYaws};
    for (int dir : dirs) {
      const int jx = ix + kAheadX[dir], jz = iz + kAheadZ[dir];
      if (jx < 0 || jz < 0 || jx >= kitchen::kGridCells || jz >= kitchen::kGridCells) continue;
      if (!m.walkable[kitchen::cell_index(jx, jz)]) continue;
      next[n++] = state_of(jx, jz, yaw, pitch);
    }
    if (pitch > 0) next[n++] = state_of(ix, iz, yaw, pitch - 1);
    if (pitch + 1 < kitchen::kNumPitches) next[n++] = state_of(ix, iz, yaw, pitch + 1);
    next[n++] = state_of(ix, iz, (yaw + 1) % kYaws, pitch);
    next[n++] = state_of(ix, iz, (yaw + 3) % kYaws, pitch);
    for (int k = 0; k < n; ++k)
      if (dist[next[k]] < 0) {
        dist[next[k]] = dist[s] + 1;
        queue.push_back(next[k]);
      }
  }
  return -1;
}

}  // namespace

ReachSurvey reach_survey(const kitchen::Model& m) {
  ReachSurvey out;
  ExploreStats stages;
  explore_stats_init(stages, m, false);
  out.num_stages = stages.num_stages;
  for (int k = 0; k < stages.num_stages; ++k) out.stages[k].stage = stages.stages[k];

  kitchen::Data d0;
  kitchen::reset_at_spawn(m, d0, 1, kitchen::kNumSpawns / 2);
  auto r = std::make_unique<kitchen::Renderer>();
  kitchen::renderer_init(*r, m);
  auto st = std::make_unique<kitchen::InstanceStats>();
  auto d = std::make_unique<kitchen::Data>();
  std::vector<std::vector<char>> good(out.num_stages, std::vector<char>(kStates, 0));
  for (int ix = 0; ix < kitchen::kGridCells; ++ix)
    for (int iz = 0; iz < kitchen::kGridCells; ++iz) {
      if (!m.walkable[kitchen::cell_index(ix, iz)]) continue;
      bool cell_reach[kMaxExploreStages] = {}, cell_pixels[kMaxExploreStages] = {};
      for (int yaw = 0; yaw < kYaws; ++yaw)
        for (int pitch = 0; pitch < kitchen::kNumPitches; ++pitch) {
          *d = d0;
          d->agent_ix = static_cast<std::int8_t>(ix);
          d->agent_iz = static_cast<std::int8_t>(iz);
          d->agent_yaw = static_cast<std::uint8_t>(yaw);
          d->agent_pitch = static_cast<std::uint8_t>(pitch);
          kitchen::refresh_visible_geometric(m, *d);  // the projected-bounds test
          kitchen::render_raster(m, *d, *r);
          kitchen::render_resolve(*r, nullptr, st.get(), false);
          ++out.poses;
          for (int k = 0; k < out.num_stages; ++k) {
            ReachStage& g = out.stages[k];
            bool reach = false, screen = false, pixels = false, bbox = false, bounds = false;
            for (int i = 0; i < m.num_objects; ++i) {
              if (!m.objects[i].interactable || !stage_target(m, *d, g.stage, i)) continue;
              if (kitchen::eye_distance(m, *d, i) > kitchen::kMaxInteractDist) continue;
              reach = true;
              const std::uint32_t c = st->count[i + 1];
              const float box_area = c ? static_cast<float>(st->x1[i + 1] - st->x0[i + 1]) *
                                             static_cast<float>(st->y1[i + 1] - st->y0[i + 1])
                                       : 0.0f;
              screen |= c > 0;
              pixels |= static_cast<float>(c) > kitchen::kMinVisiblePixels;
              bbox |= box_area > kitchen::kMinVisiblePixels;
              bounds |= listed(*d, i);
              g.max_pixels = std::max(g.max_pixels, c);
            }
            g.poses_reachable += reach;
            g.poses_on_screen += screen;
            g.poses_pixels += pixels;
            g.poses_pixel_bbox += bbox;
            g.poses_bounds += bounds;
            cell_reach[k] |= reach;
            cell_pixels[k] |= pixels;
            good[k][state_of(ix, iz, yaw, pitch)] = pixels;
          }
        }
      for (int k = 0; k < out.num_stages; ++k) {
        out.stages[k].cells_reachable += cell_reach[k];
        out.stages[k].cells_pixels += cell_pixels[k];
      }
    }
  for (int k = 0; k < out.num_stages; ++k) {
    ReachStage& g = out.stages[k];
    long sum = 0;
    int worst = -1;
    bool all = true;
    for (int s = 0; s < kitchen::kNumSpawns; ++s) {
      const int cell = m.spawn_cells[s];
      const int n = nav_steps(m, good[k],
                              (cell * kYaws + 0) * kitchen::kNumPitches + kitchen::kPitchZeroIndex);
      if (n < 0) all = false;
      sum += n;
      worst = std::max(worst, n);
    }
    if (all) {
      g.mean_nav_steps = static_cast<double>(sum) / kitchen::kNumSpawns;
      g.max_nav_steps = worst;
    }
  }
  return out;
}

engine::Json reach_survey_json(const ReachSurvey& s) {
  engine::Json j;
  j["poses"] = s.poses;
  engine::Json stages = engine::Json::array();
  for (int k = 0; k < s.num_stages; ++k) {
    const ReachStage& g = s.stages[k];
    engine::Json x;
    x["stage"] = explore_stage_name(g.stage);
    x["poses_reachable"] = g.poses_reachable;
    x["poses_on_screen"] = g.poses_on_screen;
    x["poses_pixels"] = g.poses_pixels;
    x["poses_pixel_bbox"] = g.poses_pixel_bbox;
    x["poses_bounds"] = g.poses_bounds;
    x["max_pixels"] = g.max_pixels;
    x["cells_reachable"] = g.cells_reachable;
    x["cells_pixels"] = g.cells_pixels;
    x["mean_nav_steps"] = engine::decimals(g.mean_nav_steps, 1);
    x["max_nav_steps"] = g.max_nav_steps;
    stages.push_back(x);
  }
  j["stages"] = stages;
  return j;
}

}  // namespace agent
