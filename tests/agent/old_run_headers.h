// Run-checkpoint headers as versions 6 and 8 wrote them, field by field, for the tests that
// check old checkpoints still read:
//
//   agent_test::write_old_run_header(path, config, 6);   // no SIL-bound byte
//   agent_test::write_old_run_header(path, config, 8);   // with it; no protocol name yet
//
// Later versions are made from a current file instead (run_checkpoint_test.cc cuts the
// newer fields out), so this list never has to follow the header's growth.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "agent/serialize.h"
#include "agent/train_config.h"
#include "engine/fingerprint.h"

namespace agent_test {

inline void write_old_run_header(const std::string& path, const agent::TrainConfig& c,
                                 std::uint32_t version) {
  if (version != 6 && version != 8)
    throw std::invalid_argument("write_old_run_header: versions 6 and 8 only");
  agent::Writer w;
  w.open(path);
  const char magic[8] = {'L', 'K', 'R', 'U', 'N', 'C', 'K', 'P'};
  w.bytes(magic, sizeof magic);
  w.pod(version);
  w.pod(engine::build_fingerprint().hash);
  w.str(c.task);
  w.str(c.agent);
  w.str(c.preset);
  w.pod(c.seed);
  w.pod(c.steps);
  w.pod(c.eval_every);
  w.pod(c.eval_frames);
  w.pod(c.eval_epsilon);
  w.pod(c.learn_start);
  w.pod(c.update_every);
  w.pod(c.epsilon);
  w.pod(c.lr);
  w.pod(c.target_tau);
  w.pod(c.q_init);
  w.pod(c.model_temperature);
  if (version == 8) w.pod(static_cast<std::uint8_t>(c.sil_return_bound ? 1 : 0));
  w.pod(c.replay_frames);
  w.pod(c.sil_frames);
  w.pod(c.patch);
  w.section_end();
  w.commit();
}

}  // namespace agent_test
