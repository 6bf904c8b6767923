// The protocol table (see protocol.h).
#include "agent/protocol.h"

#include <stdexcept>

#include "agent/agents.h"

namespace agent {

namespace {

const TrainConfig kDefaults{};

// docs/results.md: every agent of the two-task runs got one update per 4 frames, lr 1e-4,
// target smoothing 0.005 and the SIL return bound; `load` its model temperature 0.05. The
// gate runs of the harder tasks needed the TD target bound (cook-potato) and epsilon from
// the first success (make-salad), and slice-apple-potato-lettuce both: `matrix` has both.
const Protocol kProtocols[] = {
    {"paper", kDefaults.update_every, kDefaults.lr, kDefaults.target_tau,
     kDefaults.model_temperature, kDefaults.sil_return_bound, kDefaults.td_target_bound,
     kDefaults.epsilon_from_first_success},
    {"results", 4, 1e-4f, 0.005f, 0.05f, true, false, false},
    {"matrix", 4, 1e-4f, 0.005f, 0.05f, true, true, true},
};

bool has_object_model(const std::string& agent_slug) {
  AgentSpec s;
  return parse_agent(agent_slug, &s) && s.aux == Aux::kObjectModel;
}

}  // namespace

const Protocol* find_protocol(const std::string& name) {
  for (const Protocol& p : kProtocols)
    if (name == p.name) return &p;
  return nullptr;
}

std::string protocol_list() {
  std::string s;
  for (const Protocol& p : kProtocols) s += (s.empty() ? "" : ", ") + std::string(p.name);
  return s;
}

void apply_protocol(TrainConfig& c, const std::string& name, const ProtocolOverrides& keep) {
  const Protocol* p = find_protocol(name);
  if (p == nullptr)
    throw std::invalid_argument("unknown protocol '" + name + "' (expected one of " +
                                protocol_list() + ")");
  c.protocol = p->name;
  if (!keep.update_every) c.update_every = p->update_every;
  if (!keep.lr) c.lr = p->lr;
  if (!keep.target_tau) c.target_tau = p->target_tau;
  if (!keep.model_temperature)
    c.model_temperature =
        has_object_model(c.agent) ? p->model_temperature : kDefaults.model_temperature;
  if (!keep.sil_return_bound) c.sil_return_bound = p->sil_return_bound;
  if (!keep.td_target_bound) c.td_target_bound = p->td_target_bound;
  if (!keep.epsilon_from_first_success)
    c.epsilon_from_first_success = p->epsilon_from_first_success;
}

std::string protocol_of(const TrainConfig& c) {
  for (const Protocol& p : kProtocols) {
    TrainConfig t = c;
    apply_protocol(t, p.name);
    if (t.update_every == 0) t.update_every = default_update_every(t.preset);
#define LK_X(name) same = same && t.name == c.name;
    bool same = true;
    LK_PROTOCOL_FIELDS(LK_X)
#undef LK_X
    if (same) return p.name;
  }
  return kProtocols[0].name;
}

}  // namespace agent
