// Drop-to-rest on FCL contacts (see contact_solver.h).
#include "engine/contact_solver.h"

#include <cmath>

namespace engine {

namespace {

// Collects the contacts between the moving set shifted by dy and the others.
int gather(const Body* moving, int nm, const Body* others, int no, float dy, ContactList& out) {
  out.items.clear();
  out.truncated = false;
  int n = 0;
  for (int a = 0; a < nm; ++a) {
    const Pose pa{moving[a].pose.p + Vec3{0, dy, 0}, moving[a].pose.q};
    for (int b = 0; b < no; ++b)
      n += collide(*moving[a].shape, pa, moving[a].id, *others[b].shape, others[b].pose,
                   others[b].id, out);
  }
  sort_contacts(out);  // one order for the whole set, whatever the gathering order
  return n;
}

}  // namespace

DropResult drop_to_rest(const Body* moving, int nm, const Body* others, int no,
                        const DropConfig& cfg) {
  DropResult r{0, 0, 0, 0, false};
  float v = 0, y = 0, last_free = 0;
  ContactList contacts;
  for (int s = 0; s < cfg.max_substeps; ++s) {
    // semi-implicit Euler: velocity first, then position
    v -= cfg.gravity * cfg.dt;
    y += v * cfg.dt;
    r.substeps = s + 1;
    if (gather(moving, nm, others, no, y, contacts) == 0) {
      last_free = y;
      continue;
    }
    // contacts are ordered by (id_a, id_b); resolve in that order: the deepest vertical one
    float push = 0;
    bool sideways = false;
    for (const Contact& c : contacts.items) {
      if (std::fabs(c.normal.y) >= 0.5f) {
        if (c.depth > push) push = c.depth;
      } else if (c.depth > 1e-4f) {
        sideways = true;
      }
    }
    y = sideways ? last_free : y + push;
    v = 0;
    r.contacts = static_cast<int>(contacts.items.size());
    r.rested = true;
    break;
  }
  r.dy = y;
  r.speed = std::fabs(v);
  return r;
}

}  // namespace engine
