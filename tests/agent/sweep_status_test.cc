#include "agent/sweep_status.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "agent/metrics.h"
#include "agent/train_config.h"

namespace {

struct Sweep {
  std::string dir;
  agent::SweepCell cell;
};

Sweep one_cell(const std::string& name) {
  Sweep s;
  s.dir = ::testing::TempDir() + name;
  std::system(("rm -rf '" + s.dir + "' && mkdir -p '" + s.dir + "/logs'").c_str());
  agent::SweepSpec spec;
  spec.tasks = {"fill-cup"};
  spec.agents = {"oracle"};
  spec.seeds = {4};
  s.cell = agent::plan_cells(spec)[0];
  agent::TrainConfig c;
  c.task = "fill-cup";
  c.agent = "oracle";
  c.seed = 4;
  c.steps = 900;
  c.update_every = agent::default_update_every(c.preset);
  s.cell.expected_config = agent::config_text(c);
  s.cell.steps = c.steps;
  return s;
}

void write(const std::string& path, const std::string& text) {
  std::system(("mkdir -p \"$(dirname '" + path + "')\"").c_str());
  std::ofstream(path, std::ios::binary) << text;
}

std::string run(const Sweep& s) {
  return s.dir + "/" + s.cell.run_dir;
}

TEST(SweepStatus, StatesFromTheRunDirectoryAndLogs) {
  Sweep s = one_cell("loadkit_sweep_status");
  agent::CellStatus st = agent::cell_status(s.dir, s.cell);
  EXPECT_EQ(st.state, agent::CellState::kPending);
  EXPECT_FALSE(st.resumable);
  EXPECT_FALSE(st.has_eval);
  EXPECT_EQ(st.exit_status, -1);

  // started, one evaluation row, stopped with a checkpoint (status 143): pending, resumable
  write(run(s) + "/config.txt", s.cell.expected_config);
  agent::MetricsRow row;
  row.step = 300;
  row.eval_success = 0.25;
  write(run(s) + "/metrics.csv", agent::metrics_header() + agent::format_row(row));
  write(run(s) + "/checkpoint.bin", "x");
  write(agent::cell_log_path(s.dir, s.cell), "step 300/900 (33%)\nloadkit: stopped by SIGTERM\n");
  agent::record_exit(s.dir, s.cell, 143);
  st = agent::cell_status(s.dir, s.cell);
  EXPECT_EQ(st.state, agent::CellState::kPending);
  EXPECT_TRUE(st.resumable);
  EXPECT_TRUE(st.has_eval);
  EXPECT_EQ(st.step, 300u);
  EXPECT_DOUBLE_EQ(st.last_eval_success, 0.25);
  EXPECT_EQ(st.exit_status, 143);
  EXPECT_EQ(st.last_log_line, "loadkit: stopped by SIGTERM");

  // an attempt that failed: failed, with its log's last line
  write(agent::cell_log_path(s.dir, s.cell), "step 300/900\nloadkit: error: bad checkpoint\n\n");
  agent::record_exit(s.dir, s.cell, 1);
  st = agent::cell_status(s.dir, s.cell);
  EXPECT_EQ(st.state, agent::CellState::kFailed);
  EXPECT_EQ(st.last_log_line, "loadkit: error: bad checkpoint");

  // while a process holds the lock the cell is running, and nobody else may take it
  const int fd = agent::try_lock_cell(s.dir, s.cell);
  ASSERT_GE(fd, 0);
  EXPECT_EQ(agent::cell_status(s.dir, s.cell).state, agent::CellState::kRunning);
  EXPECT_EQ(agent::try_lock_cell(s.dir, s.cell), -1);
  close(fd);
  EXPECT_EQ(agent::cell_status(s.dir, s.cell).state, agent::CellState::kFailed);

  // summary.txt: done, whatever an earlier attempt recorded
  write(run(s) + "/summary.txt", "done: ...\n");
  EXPECT_EQ(agent::cell_status(s.dir, s.cell).state, agent::CellState::kDone);
}

TEST(SweepStatus, AnotherRunInTheCellDirectoryIsRefusedNamingTheLine) {
  Sweep s = one_cell("loadkit_sweep_other");
  std::string other = s.cell.expected_config;
  const std::size_t at = other.find("steps 900");
  ASSERT_NE(at, std::string::npos);
  other.replace(at, 9, "steps 500000");
  write(run(s) + "/config.txt", other);
  try {
    agent::cell_status(s.dir, s.cell);
    FAIL() << "accepted another run";
  } catch (const agent::SweepError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("holds another run"), std::string::npos) << m;
    EXPECT_NE(m.find("'steps 500000'"), std::string::npos) << m;
    EXPECT_NE(m.find("'steps 900'"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  // a run without config.txt is not taken for this cell's either
  std::system(("rm '" + run(s) + "/config.txt'").c_str());
  write(run(s) + "/checkpoint.bin", "x");
  EXPECT_THROW(agent::cell_status(s.dir, s.cell), agent::SweepError);
}

TEST(SweepStatus, LastLineKeepsWhatAProgressBarDrewLast) {
  Sweep s = one_cell("loadkit_sweep_lastline");
  const std::string p = s.dir + "/log.txt";
  write(p, "first\n[###...] 10%\r[######] 20%\r\n\n");
  EXPECT_EQ(agent::last_line(p), "[######] 20%");
  EXPECT_EQ(agent::last_line(s.dir + "/none.txt"), "");
  std::string big(10000, 'x');
  write(p, big + "\nlast line\n");
  EXPECT_EQ(agent::last_line(p), "last line");
}

TEST(SweepStatus, TableAndJson) {
  Sweep s = one_cell("loadkit_sweep_json");
  agent::CellStatus st;
  st.state = agent::CellState::kFailed;
  st.step = 300;
  st.has_eval = true;
  st.last_eval_success = 0.5;
  st.exit_status = 1;
  st.last_log_line = "loadkit: error: \"quoted\" \\ text";
  const std::string table = agent::status_table({s.cell}, {st});
  EXPECT_NE(table.find("fill-cup-oracle-4"), std::string::npos);
  EXPECT_NE(table.find("failed"), std::string::npos);
  EXPECT_NE(table.find("0.500"), std::string::npos);
  EXPECT_NE(table.find("1 cells: 0 done, 0 running, 1 failed, 0 pending"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(agent::status_json({s.cell}, {st}));
  ASSERT_EQ(j.at("cells").size(), 1u);
  const nlohmann::json& c = j["cells"][0];
  EXPECT_EQ(c.at("cell"), 0);
  EXPECT_EQ(c.at("task"), "fill-cup");
  EXPECT_EQ(c.at("agent"), "oracle");
  EXPECT_EQ(c.at("seed"), 4);
  EXPECT_EQ(c.at("state"), "failed");
  EXPECT_EQ(c.at("step"), 300);
  EXPECT_EQ(c.at("steps"), 900);
  EXPECT_DOUBLE_EQ(c.at("last_eval_success").get<double>(), 0.5);
  EXPECT_EQ(c.at("exit_status"), 1);
  EXPECT_EQ(c.at("last_log_line"), st.last_log_line);
  agent::CellStatus fresh;
  const nlohmann::json k = nlohmann::json::parse(agent::status_json({s.cell}, {fresh}));
  EXPECT_TRUE(k["cells"][0].at("last_eval_success").is_null());
  EXPECT_TRUE(k["cells"][0].at("exit_status").is_null());
}

}  // namespace
