// The agent slugs of the paper's experiments and what each one is made of.
//
//   agent::AgentSpec spec;
//   if (!agent::parse_agent("load", &spec)) ...        // unknown slug: false
//   nets::ModelConfig cfg = nets::config_by_name("compact");
//   agent::apply(spec, cfg);                           // variant + object input
//   spec.aux == agent::Aux::kObjectModel;              // which auxiliary loss is wired
//
// One X-macro list declares every slug once: the CLI, the report and the tests iterate it.
#pragma once

#include <string>

#include "nets/models.h"

namespace agent {

// Auxiliary tasks (paper section 5 baselines, appendix A).
enum class Aux {
  kNone,         // sparse reward only
  kObjectModel,  // LOAD's Attentive Object-Model (eqs. 4-7)
  kOcn,          // Object Contrastive Network
  kCobra,        // COBRA object model (beta-VAE + prediction through the decoder)
};

// clang-format off
//   X(id, slug, variant, object input, aux, model uses attention, label)
#define LK_AGENTS(X)                                                                          \
  X(Aodqn, "aodqn", kAttention, kPixels, kNone, false, "Attentive Object-DQN")               \
  X(Load, "load", kAttention, kPixels, kObjectModel, true, "LOAD")                            \
  X(Ocn, "ocn", kAttention, kPixels, kOcn, false, "OCN")                                      \
  X(Cobra, "cobra", kAttention, kPixels, kCobra, false, "COBRA Object-Model")                 \
  X(Oracle, "oracle", kAttention, kOracle, kNone, false, "Ground-Truth Object-Information")   \
  X(Dqn, "dqn", kNoAttention, kPixels, kNone, false, "DQN (no attention)")                    \
  X(DqnAvg, "dqn-avg", kMeanPool, kPixels, kNone, false, "DQN (object average)")              \
  X(LoadNoAttn, "load-noattn", kAttention, kPixels, kObjectModel, false, "LOAD (model w/o attention)") \
  X(OracleCategory, "oracle-category", kAttention, kOracleCategory, kNone, false, "Oracle (category only)")
// clang-format on

enum class AgentId {
#define LK_X(id, slug, variant, input, aux, attn, label) id,
  LK_AGENTS(LK_X)
#undef LK_X
};
inline constexpr int kNumAgents = 9;

struct AgentSpec {
  AgentId id;
  const char* slug;
  nets::Variant variant;
  nets::ObjectInput objects;
  Aux aux;
  bool model_attention;  // the object model reads the policy's attention A (eq. 8)
  const char* label;     // for plots and tables
};

const AgentSpec& agent_spec(AgentId id);
bool parse_agent(const std::string& slug, AgentSpec* out);
std::string agent_list();  // "aodqn, load, ..." for error messages
void apply(const AgentSpec& spec, nets::ModelConfig& cfg);
inline bool uses_pixels(const AgentSpec& s) {
  return s.objects == nets::ObjectInput::kPixels;
}

}  // namespace agent
