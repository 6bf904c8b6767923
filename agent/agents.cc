#include "agent/agents.h"

namespace agent {

namespace {
const AgentSpec kSpecs[kNumAgents] = {
#define LK_X(id, slug, variant, input, aux, attn, label) \
  {AgentId::id, slug, nets::Variant::variant, nets::ObjectInput::input, Aux::aux, attn, label},
    LK_AGENTS(LK_X)
#undef LK_X
};
}  // namespace

const AgentSpec& agent_spec(AgentId id) {
  return kSpecs[static_cast<int>(id)];
}

bool parse_agent(const std::string& slug, AgentSpec* out) {
  for (const AgentSpec& s : kSpecs) {
    if (slug == s.slug) {
      *out = s;
      return true;
    }
  }
  return false;
}

std::string agent_list() {
  std::string r;
  for (const AgentSpec& s : kSpecs) {
    if (!r.empty()) r += ", ";
    r += s.slug;
  }
  return r;
}

void apply(const AgentSpec& spec, nets::ModelConfig& cfg) {
  cfg.variant = spec.variant;
  cfg.objects = spec.objects;
}

}  // namespace agent
