// summary.txt: the line a finished run writes, and its strict reader.
#include "agent/run_summary.h"

#include <gtest/gtest.h>

#include <string>

#include "agent/serialize.h"

namespace {

agent::RunSummary example() {
  agent::RunSummary s;
  s.task = "slice-bread";
  s.agent = "load";
  s.preset = "compact";
  s.seed = 1;
  s.steps = 500000;
  s.episodes = 23112;
  s.max_eval_success = 1.0;
  s.final_eval_success = 0.997;
  s.updates = 124751;
  s.train_seconds = 14005;
  s.weights = 0x093eba7bf6020c80ull;
  return s;
}

const char kLine[] =
    "done: task slice-bread agent load preset compact seed 1 steps 500000 episodes 23112 max "
    "eval success 1.000 final 0.997 updates 124751 train time 14005 s weights 093eba7bf6020c80\n";

TEST(RunSummary, TheLineIsTheOneRunsHaveWrittenAndReadsBack) {
  EXPECT_EQ(agent::summary_text(example()), kLine);
  const agent::RunSummary r = agent::parse_summary("summary.txt", kLine);
  EXPECT_EQ(r.task, "slice-bread");
  EXPECT_EQ(r.agent, "load");
  EXPECT_EQ(r.preset, "compact");
  EXPECT_EQ(r.seed, 1u);
  EXPECT_EQ(r.steps, 500000u);
  EXPECT_EQ(r.episodes, 23112u);
  EXPECT_EQ(r.max_eval_success, 1.0);
  EXPECT_EQ(r.final_eval_success, 0.997);
  EXPECT_EQ(r.updates, 124751u);
  EXPECT_EQ(r.train_seconds, 14005.0);
  EXPECT_EQ(r.weights, 0x093eba7bf6020c80ull);
  EXPECT_EQ(agent::summary_text(r), kLine);
}

TEST(RunSummary, AnythingElseIsRefusedInOneLineNamingTheFile) {
  const std::string good = kLine;
  const auto refusal = [](const std::string& text) -> std::string {
    try {
      agent::parse_summary("run/summary.txt", text);
    } catch (const agent::FormatError& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("run/summary.txt: not a run summary (", 0), 0u)
          << e.what();
      return e.what();
    }
    return "accepted";
  };
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  EXPECT_EQ(refusal(good), "accepted");
  EXPECT_NE(refusal("").find("one line"), std::string::npos);
  EXPECT_NE(refusal(good.substr(0, good.size() - 1)).find("one line"), std::string::npos);
  EXPECT_NE(refusal(good + good).find("one line"), std::string::npos);
  EXPECT_NE(refusal(with("done:", "stopped:")).find("\"done:\" expected"), std::string::npos);
  EXPECT_NE(refusal(with("episodes 23112", "episodes -3")).find("episodes -3"), std::string::npos);
  // a missing value: the next word is read as it, and the words are then out of place
  EXPECT_NE(refusal(with("updates 124751", "updates")).find("\"train\" expected"),
            std::string::npos);
  EXPECT_NE(refusal(with("time 14005", "time nan")).find("train time nan"), std::string::npos);
  EXPECT_NE(refusal(with("final 0.997", "final 1.500")).find("success rates"), std::string::npos);
  EXPECT_NE(refusal(with("093eba7bf6020c80", "093EBA7BF6020C80")).find("weights"),
            std::string::npos);
  EXPECT_NE(refusal(with("093eba7bf6020c80", "093eba7b")).find("weights"), std::string::npos);
  EXPECT_NE(refusal(with("093eba7bf6020c80\n", "093eba7bf6020c80 more\n")).find("text after"),
            std::string::npos);
}

}  // namespace
