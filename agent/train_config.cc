// Checking and recording a run's configuration (see train_config.h).
#include "agent/train_config.h"

#include <cstring>
#include <sstream>
#include <stdexcept>

#include "agent/agents.h"
#include "agent/protocol.h"
#include "kitchen/model.h"
#include "kitchen/observation_contract.h"
#include "nets/thread_pool.h"

namespace agent {

namespace {

// config.txt's value of one field, by type
void put_value(std::ostream& o, const std::string& v) {
  o << v;
}
void put_value(std::ostream& o, bool v) {
  o << (v ? 1 : 0);
}
void put_value(std::ostream& o, const EpsilonSchedule& e) {
  o << e.start << " -> " << e.end << " over " << e.fraction << " of the steps";
}
template <class T>
void put_value(std::ostream& o, const T& v) {
  o << v;
}

// A setting added after config.txt's lines settled is written only when it is on, so that
// the config.txt of a run without it (and a sweep's expected config.txt of such a run) is
// the one earlier builds wrote.
bool left_out(const TrainConfig& c, const char* name) {
  if (std::strcmp(name, "epsilon_from_first_success") == 0) return !c.epsilon_from_first_success;
  if (std::strcmp(name, "td_target_bound") == 0) return !c.td_target_bound;
  return false;
}

}  // namespace

int default_update_every(const std::string& preset) {
  return preset == "compact" ? 8 : 4;
}

nets::ModelConfig with_observation_contract(nets::ModelConfig c) {
  c.ego_size = kitchen::kEgoSize;
  c.loc_in = kitchen::kLocSize;
  c.max_objects = kitchen::kMaxVisible;
  c.oracle_features = kitchen::kOracleFeatures;
  c.oracle_categories = kitchen::kOracleCategorySlots;
  return c;
}

nets::ModelConfig net_config(const std::string& preset) {
  if (preset == "tiny") {
    nets::ModelConfig c = with_observation_contract({});
    c.preset = "tiny";
    c.ego.convs.push_back({4, 8, 8, 0});  // 84 -> 10
    c.ego.fc_out = 16;
    c.obj.convs.push_back({4, 8, 8, 0});  // 32 -> 4
    c.obj.fc_out = 16;
    c.loc_hidden = 16;
    c.loc_out = 16;
    c.oracle_hidden = 16;
    c.q_hidden = 32;
    c.d_k = 8;
    return c;
  }
  return with_observation_contract(nets::config_by_name(preset.c_str()));
}

void validate(const TrainConfig& c) {
  kitchen::TaskId t;
  if (!kitchen::parse_task(c.task, &t))
    throw std::invalid_argument("unknown task '" + c.task + "' (expected one of " +
                                kitchen::task_list() + ")");
  AgentSpec s;
  if (!parse_agent(c.agent, &s))
    throw std::invalid_argument("unknown agent '" + c.agent + "' (expected one of " + agent_list() +
                                ")");
  if (c.preset != "paper" && c.preset != "compact" && c.preset != "tiny")
    throw std::invalid_argument("unknown preset '" + c.preset + "' (expected paper|compact|tiny)");
  if (find_protocol(c.protocol) == nullptr)
    throw std::invalid_argument("unknown protocol '" + c.protocol + "' (expected one of " +
                                protocol_list() + ")");
  if (c.steps == 0 || c.eval_every == 0)
    throw std::invalid_argument("steps and eval-every must be > 0");
  if (c.threads < 1 || c.threads > nets::kMaxThreads)
    throw std::invalid_argument("threads must be in [1, " + std::to_string(nets::kMaxThreads) +
                                "]");
  // 0 = the preset's default_update_every (resolved when the run is built)
  if (c.update_every < 0) throw std::invalid_argument("update-every must be >= 1");
  if (c.patch != 32 && c.patch != 64) throw std::invalid_argument("patch must be 32 or 64");
  visibility_of(c);
  kitchen::check_layout(c.layout);
  if (c.replay_frames < 1024 || c.sil_frames < 1024)
    throw std::invalid_argument("replay and SIL buffers need at least 1024 frames");
  if (!(c.eval_epsilon >= 0.0f && c.eval_epsilon <= 1.0f) ||
      !(c.epsilon.fraction >= 0.0f && c.epsilon.fraction <= 1.0f))
    throw std::invalid_argument("epsilon values must lie in [0, 1]");
  if (!(c.lr > 0.0f && c.lr < 1.0f)) throw std::invalid_argument("lr must lie in (0, 1)");
  if (!(c.target_tau > 0.0f && c.target_tau <= 1.0f))
    throw std::invalid_argument("target-tau must lie in (0, 1]");
  if (!(c.model_temperature > 0.0f && c.model_temperature <= 100.0f))
    throw std::invalid_argument("model-temperature must lie in (0, 100]");
  if (!(c.q_init >= -1000.0f && c.q_init <= 1000.0f))
    throw std::invalid_argument("q-init must lie in [-1000, 1000]");
}

kitchen::Visibility visibility_of(const TrainConfig& c) {
  kitchen::Visibility v;
  if (!kitchen::parse_rendered_visibility(c.visibility, &v))
    throw std::invalid_argument("unknown visibility '" + c.visibility +
                                "' (expected rendered|pixel-box)");
  return v;
}

kitchen::KitchenConfig kitchen_config_of(const TrainConfig& c) {
  kitchen::KitchenConfig kc;
  kc.visibility = visibility_of(c);
  kc.layout = c.layout;
  return kc;
}

std::string config_text(const TrainConfig& c) {
  std::ostringstream o;
#define LK_X(name, since)    \
  if (!left_out(c, #name)) { \
    o << #name " ";          \
    put_value(o, c.name);    \
    o << "\n";               \
  }
  LK_TRAIN_CONFIG(LK_X)
#undef LK_X
  return o.str();
}

}  // namespace agent
