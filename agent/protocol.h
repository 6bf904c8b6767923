// Named learning protocols: one name for a set of learning settings, so a script or a
// document says `--protocol results` instead of retyping the flags (docs/agent.md
// "Protocols").
//
//   agent::TrainConfig c;  c.agent = "load";
//   agent::apply_protocol(c, "results");           // update-every 4, lr 1e-4, ...
//   agent::ProtocolOverrides keep;  keep.lr = true; // a setting given explicitly ...
//   agent::apply_protocol(c, "results", keep);      // ... keeps the value it has
//
// `paper` is TrainConfig's defaults (the paper's hyperparameters, the preset's update
// ratio); `results` is the protocol of docs/results.md's two-task runs; `matrix` is
// `results` with the TD target bound and epsilon from the first success, the one protocol
// under which the oracle learns every task (docs/results.md "Every task learnable"). The
// run records the name (config.txt, checkpoint) beside every value it ran with.
#pragma once

#include <string>

#include "agent/train_config.h"

namespace agent {

// The settings a protocol sets: X(TrainConfig field).
#define LK_PROTOCOL_FIELDS(X) \
  X(update_every)             \
  X(lr)                       \
  X(target_tau)               \
  X(model_temperature)        \
  X(sil_return_bound)         \
  X(td_target_bound)          \
  X(epsilon_from_first_success)

struct Protocol {
  const char* name;
  int update_every;  // 0: the preset's default_update_every
  float lr, target_tau;
  float model_temperature;  // for agents with the LOAD object model (others: the default)
  bool sil_return_bound;
  bool td_target_bound;
  bool epsilon_from_first_success;
};

// Which protocol settings were given explicitly (apply_protocol leaves them as they are).
struct ProtocolOverrides {
#define LK_X(name) bool name = false;
  LK_PROTOCOL_FIELDS(LK_X)
#undef LK_X
};

const Protocol* find_protocol(const std::string& name);  // nullptr: unknown
std::string protocol_list();                             // "paper, results, matrix" for errors

// Sets c.protocol and every setting of the protocol that `keep` does not name; the model
// temperature follows c.agent (set it first). Throws std::invalid_argument (one line that
// lists the protocols) for an unknown name.
void apply_protocol(TrainConfig& c, const std::string& name, const ProtocolOverrides& keep = {});

// The protocol a configuration's settings are exactly (update_every as resolved, i.e. the
// preset's default for `paper`); "paper" when none matches. How a checkpoint written
// before protocols were recorded is named.
std::string protocol_of(const TrainConfig& c);

}  // namespace agent
