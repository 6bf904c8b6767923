// agent/protocol.h: the named protocols set the documented values, explicit settings
// are kept, and an unknown name is refused in one line that lists the valid ones.
#include "agent/protocol.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace {

agent::TrainConfig config_for(const char* agent_slug) {
  agent::TrainConfig c;
  c.agent = agent_slug;
  return c;
}

// docs/results.md's settings: --update-every 4 --lr 1e-4 --target-tau 0.005 --sil-bound,
// and --model-temperature 0.05 for load (the agents with the LOAD object model)
TEST(Protocol, ResultsSetsTheDocumentedValues) {
  agent::TrainConfig c = config_for("load");
  agent::apply_protocol(c, "results");
  EXPECT_EQ(c.protocol, "results");
  EXPECT_EQ(c.update_every, 4);
  EXPECT_EQ(c.lr, 1e-4f);
  EXPECT_EQ(c.target_tau, 0.005f);
  EXPECT_EQ(c.model_temperature, 0.05f);
  EXPECT_TRUE(c.sil_return_bound);
  EXPECT_FALSE(c.td_target_bound);
  EXPECT_FALSE(c.epsilon_from_first_success);
  for (const char* slug : {"aodqn", "oracle"}) {
    agent::TrainConfig o = config_for(slug);
    agent::apply_protocol(o, "results");
    EXPECT_EQ(o.update_every, 4) << slug;
    EXPECT_EQ(o.lr, 1e-4f) << slug;
    EXPECT_EQ(o.target_tau, 0.005f) << slug;
    EXPECT_TRUE(o.sil_return_bound) << slug;
    EXPECT_EQ(o.model_temperature, agent::TrainConfig{}.model_temperature) << slug;
  }
}

// results with the two settings the gate runs of the harder tasks needed
TEST(Protocol, MatrixIsResultsWithTheTdBoundAndEpsilonFromTheFirstSuccess) {
  for (const char* slug : {"load", "oracle"}) {
    agent::TrainConfig m = config_for(slug), r = config_for(slug);
    agent::apply_protocol(m, "matrix");
    agent::apply_protocol(r, "results");
    EXPECT_EQ(m.protocol, "matrix");
    EXPECT_TRUE(m.td_target_bound) << slug;
    EXPECT_TRUE(m.epsilon_from_first_success) << slug;
    r.td_target_bound = r.epsilon_from_first_success = true;
    r.protocol = "matrix";
    EXPECT_EQ(agent::config_text(m), agent::config_text(r)) << slug;
  }
}

TEST(Protocol, PaperIsTheDefaults) {
  agent::TrainConfig c = config_for("load");
  agent::apply_protocol(c, "matrix");
  agent::apply_protocol(c, "paper");
  const agent::TrainConfig d;
  EXPECT_EQ(c.protocol, "paper");
  EXPECT_EQ(c.update_every, d.update_every);
  EXPECT_EQ(c.lr, d.lr);
  EXPECT_EQ(c.target_tau, d.target_tau);
  EXPECT_EQ(c.model_temperature, d.model_temperature);
  EXPECT_EQ(c.sil_return_bound, d.sil_return_bound);
  EXPECT_EQ(c.td_target_bound, d.td_target_bound);
  EXPECT_EQ(c.epsilon_from_first_success, d.epsilon_from_first_success);
}

TEST(Protocol, ExplicitSettingsAreKept) {
  agent::TrainConfig c = config_for("load");
  c.lr = 2e-4f;
  c.sil_return_bound = false;
  agent::ProtocolOverrides keep;
  keep.lr = true;
  keep.sil_return_bound = true;
  agent::apply_protocol(c, "results", keep);
  EXPECT_EQ(c.lr, 2e-4f);
  EXPECT_FALSE(c.sil_return_bound);
  EXPECT_EQ(c.target_tau, 0.005f);  // the others still follow the protocol
  EXPECT_EQ(c.model_temperature, 0.05f);
  // a setting the protocol turns on stays off when given off
  agent::TrainConfig m = config_for("oracle");
  agent::ProtocolOverrides keep_td;
  keep_td.td_target_bound = true;
  agent::apply_protocol(m, "matrix", keep_td);
  EXPECT_FALSE(m.td_target_bound);
  EXPECT_TRUE(m.epsilon_from_first_success);
}

TEST(Protocol, UnknownNameIsRefusedListingTheValidOnes) {
  agent::TrainConfig c = config_for("load");
  try {
    agent::apply_protocol(c, "resluts");
    ADD_FAILURE() << "an unknown protocol was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_EQ(m, "unknown protocol 'resluts' (expected one of paper, results, matrix)");
  }
  c.protocol = "resluts";
  EXPECT_THROW(agent::validate(c), std::invalid_argument);
}

// how a checkpoint written before the name was recorded is named
TEST(Protocol, SettingsNameTheirProtocol) {
  agent::TrainConfig c = config_for("load");
  agent::apply_protocol(c, "results");
  EXPECT_EQ(agent::protocol_of(c), "results");
  agent::apply_protocol(c, "matrix");
  EXPECT_EQ(agent::protocol_of(c), "matrix");
  c.td_target_bound = false;
  EXPECT_EQ(agent::protocol_of(c), "paper");
  agent::apply_protocol(c, "results");
  c.lr = 2e-4f;
  EXPECT_EQ(agent::protocol_of(c), "paper");
  agent::TrainConfig d = config_for("oracle");
  d.update_every = agent::default_update_every(d.preset);
  EXPECT_EQ(agent::protocol_of(d), "paper");
}

}  // namespace
