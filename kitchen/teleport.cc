// Teleport navigation for the dataset tool (see teleport.h).
#include "kitchen/teleport.h"

#include <algorithm>

#include "kitchen/rules.h"
#include "kitchen/step.h"
#include "kitchen/visibility.h"

namespace kitchen {

namespace {

// pitch indices tried per (cell, yaw): level, slightly down, slightly up, down, up
constexpr int kPitchOrder[kNumPitches] = {2, 3, 1, 4, 0};

struct Candidate {
  float dist2;
  int cell;
};

}  // namespace

int visible_slot(const Data& d, int id) {
  for (int k = 0; k < static_cast<int>(d.visible.size()); ++k)
    if (d.visible[k] == id) return k;
  return -1;
}

bool teleport_to(const Model& m, Data& d, int id) {
  if (id < 0 || id >= m.num_objects || !d.active[id]) return false;
  const engine::Vec3 c = (d.aabb[id].lo + d.aabb[id].hi) * 0.5f;
  Candidate cells[kGridCells * kGridCells];
  int n = 0;
  for (int ix = 0; ix < kGridCells; ++ix)
    for (int iz = 0; iz < kGridCells; ++iz) {
      const int cell = cell_index(ix, iz);
      if (!m.walkable[cell]) continue;
      const float dx = cell_coord(ix) - c.x, dz = cell_coord(iz) - c.z;
      cells[n++] = {dx * dx + dz * dz, cell};
    }
  std::sort(cells, cells + n, [](const Candidate& a, const Candidate& b) {
    if (a.dist2 != b.dist2) return a.dist2 < b.dist2;
    return a.cell < b.cell;
  });
  // try viewpoints on a copy; d changes only on success
  static thread_local Data probe;
  probe = d;
  for (int k = 0; k < n; ++k) {
    probe.agent_ix = static_cast<std::int8_t>(cells[k].cell / kGridCells);
    probe.agent_iz = static_cast<std::int8_t>(cells[k].cell % kGridCells);
    for (int yaw = 0; yaw < 4; ++yaw)
      for (int pitch : kPitchOrder) {
        probe.agent_yaw = static_cast<std::uint8_t>(yaw);
        probe.agent_pitch = static_cast<std::uint8_t>(pitch);
        if (eye_distance(m, probe, id) > kMaxInteractDist) continue;
        refresh_visible_geometric(m, probe);
        if (visible_slot(probe, id) < 0) continue;
        // the held object (and what it carries) follows the hand, as step() does
        if (probe.held_id != kNone) {
          const engine::Vec3 target = hand_position(m, probe);
          move_with_contents(m, probe, probe.held_id, target - probe.pose[probe.held_id].p);
          refresh_visible_geometric(m, probe);
          if (visible_slot(probe, id) < 0) {
            probe = d;  // the carried object hides the target here: undo and go on
            probe.agent_ix = static_cast<std::int8_t>(cells[k].cell / kGridCells);
            probe.agent_iz = static_cast<std::int8_t>(cells[k].cell % kGridCells);
            continue;
          }
        }
        d = probe;
        return true;
      }
  }
  return false;
}

}  // namespace kitchen
