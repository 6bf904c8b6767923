#include "agent/report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>

#include "agent/metrics.h"
#include "agent/paper_results.h"

namespace {

void fake_run(const std::string& dir, const std::string& agent, int seed,
              const std::vector<double>& success, const std::vector<int>& episodes = {},
              const std::vector<int>& successes = {}, const std::string& settings = "") {
  std::system(("mkdir -p '" + dir + "'").c_str());
  std::ofstream(dir + "/config.txt")
      << "task fill-cup\nagent " << agent << "\nseed " << seed << "\n"
      << settings;
  std::ofstream m(dir + "/metrics.csv");
  m << agent::metrics_header();
  for (std::size_t i = 0; i < success.size(); ++i) {
    agent::MetricsRow r;
    r.step = 25000 * (i + 1);
    r.eval_success = success[i];
    if (i < episodes.size()) r.train_episodes = episodes[i], r.train_successes = successes[i];
    m << agent::format_row(r);
  }
}

TEST(Report, MeanStandardErrorAucAndTable) {
  const std::string root = ::testing::TempDir() + "loadkit_report";
  std::system(("rm -rf '" + root + "'").c_str());
  fake_run(root + "/a", "load", 1, {0.2, 0.6});
  fake_run(root + "/b", "load", 2, {0.4, 0.8, 0.9});  // one row more than seed 1
  fake_run(root + "/c", "oracle", 1, {0.5, 1.0});
  const agent::Report r = agent::aggregate(agent::load_runs({root}));
  ASSERT_EQ(r.curves.size(), 2u);
  const agent::Curve& load = r.curves[0];  // slug order: load before oracle
  EXPECT_EQ(load.agent, "load");
  EXPECT_EQ(load.seeds, 2);
  ASSERT_EQ(load.step.size(), 2u);  // only the steps both seeds reached
  EXPECT_NEAR(load.mean[1], 0.7, 1e-12);
  EXPECT_NEAR(load.se[1], std::sqrt(0.02) / std::sqrt(2.0), 1e-12);  // sd 0.1414 / sqrt 2
  EXPECT_NEAR(load.max_mean, 0.7, 1e-12);
  // AUC from (0, 0): load 0.5*0.3*25k + 0.5*(0.3+0.7)*25k; oracle 0.5*0.5*25k + 0.5*1.5*25k
  EXPECT_NEAR(load.oracle_auc_pct, 100.0 * (0.15 + 0.5) / (0.25 + 0.75), 1e-9);
  const std::string md = agent::report_markdown(r);
  // seed 2 went further: the cell says to which step it pools; the oracle's one seed does not
  // beside each cell, the paper's Table 3 cell (fill-cup: LOAD 94.5 ± 1.0, oracle 95.2 ± 0.4)
  EXPECT_NE(md.find("| LOAD (`load`) | 70.0 ± 10.0 (2, to 50K); paper 94.5 ± 1.0 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("(`oracle`) | 100.0 ± 0.0 (1); paper 95.2 ± 0.4 |"), std::string::npos) << md;
  // the plot draws something in each series' colour
  const std::vector<std::uint8_t> rgb =
      agent::render_plot(agent::task_plot(r, "fill-cup"), 400, 300);
  int red = 0;
  for (std::size_t i = 0; i < rgb.size(); i += 3) red += rgb[i] == 214 && rgb[i + 1] == 39;
  EXPECT_GT(red, 50);
  EXPECT_NE(agent::plot_svg(agent::task_plot(r, "fill-cup"), 400, 300).find("polyline"),
            std::string::npos);
}

// An oracle whose curve ends first (its run in progress): the ratio covers only the
// oracle's steps, and the table says to which step, since it is not the whole curve's.
TEST(Report, OracleAucPercentSaysWhereAShorterOracleEnds) {
  const std::string root = ::testing::TempDir() + "loadkit_report_short_oracle";
  std::system(("rm -rf '" + root + "'").c_str());
  fake_run(root + "/a", "load", 1, {0.2, 0.6, 1.0});
  fake_run(root + "/c", "oracle", 1, {0.4});
  const agent::Report r = agent::aggregate(agent::load_runs({root}));
  ASSERT_EQ(r.curves.size(), 2u);
  EXPECT_NEAR(r.curves[0].oracle_auc_pct, 100.0 * 0.1 / 0.2, 1e-9);  // 0-25K: 0.5*0.2 / 0.5*0.4
  EXPECT_EQ(r.curves[0].oracle_auc_to, 25000);
  const std::string md = agent::report_markdown(r);
  EXPECT_NE(md.find("| fill-cup | load | 1 | 75000 | 0.433 | 50.0 (to 25K) |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| fill-cup | oracle | 1 | 25000 | 0.200 | 100.0 |"), std::string::npos) << md;
}

// The paper's sample-efficiency claim is a count: closest to the oracle's AUC on k tasks.
// Per task the closest agent other than the oracle (all of a tie), then per agent on how
// many of the tasks it was compared on; an agent without the paper's cell has none.
TEST(Report, ClosestToTheOracleCountsTasksAndTies) {
  const std::string root = ::testing::TempDir() + "loadkit_report_closest";
  std::system(("rm -rf '" + root + "'").c_str());
  fake_run(root + "/o", "oracle", 1, {0.5, 1.0});
  fake_run(root + "/l", "load", 1, {0.2, 0.6});
  fake_run(root + "/a", "aodqn", 1, {0.2, 0.6});  // a tie with load
  fake_run(root + "/d", "dqn", 1, {0.0, 0.1});
  const std::string md = agent::report_markdown(agent::aggregate(agent::load_runs({root})));
  EXPECT_NE(md.find("| fill-cup | aodqn, load | 50.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Closest on: aodqn 1 of 1; load 1 of 1; dqn 0 of 1 tasks"), std::string::npos)
      << md;
  // dqn is not in the paper's Table 3: its cell has no "paper" part
  EXPECT_NE(md.find("(`dqn`) | 10.0 ± 0.0 (1) |"), std::string::npos) << md;
  double mean = 0, se = 0;
  EXPECT_TRUE(agent::paper_max_success("slice-apple-potato-lettuce", "oracle", &mean, &se));
  EXPECT_EQ(mean, 80.2);  // the paper's lowest oracle cell
  EXPECT_EQ(se, 10.8);
  EXPECT_FALSE(agent::paper_max_success("fill-cup", "dqn", &mean, &se));
  EXPECT_FALSE(agent::paper_max_success("no-such-task", "load", &mean, &se));
}

// Seeds 3-5 go to the cells whose seeds 1-2 differ by more than 10 points of max success or
// AUC: the report lists those cells with each seed's figures, and says when there are none.
TEST(Report, SeedsThatDisagreeAreListedWithEachSeedsFigures) {
  const std::string root = ::testing::TempDir() + "loadkit_report_seeds";
  std::system(("rm -rf '" + root + "'").c_str());
  fake_run(root + "/l1", "load", 1, {0.2, 0.6});
  fake_run(root + "/l2", "load", 2, {0.4, 0.8});  // max 20 points apart
  fake_run(root + "/a1", "aodqn", 1, {0.5, 1.0});
  fake_run(root + "/a2", "aodqn", 2, {0.5, 0.95});  // 5 and 1.25 points: agree
  fake_run(root + "/o3", "oracle", 3, {0.1, 0.5});
  fake_run(root + "/o4", "oracle", 4, {0.5, 0.5, 1});  // AUC 20 points apart on 0-50K
  const agent::Report r = agent::aggregate(agent::load_runs({root}));
  const std::string md = agent::report_markdown(r);
  EXPECT_NE(md.find("## Seeds that disagree"), std::string::npos) << md;
  EXPECT_NE(md.find("2 of the 3 cells of two or more seeds"), std::string::npos) << md;
  // AUC from (0, 0) to 50K: load (0.1 + 0.4) / 2 and (0.2 + 0.6) / 2
  EXPECT_NE(md.find("| fill-cup | load | 1, 2 | 60.0, 80.0 | 25.0, 40.0 |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| fill-cup | oracle | 3, 4 | 50.0, 50.0 | 17.5, 37.5 |"), std::string::npos)
      << md;
  EXPECT_EQ(md.find("| fill-cup | aodqn | 1, 2 |"), std::string::npos) << md;
  std::system(("rm -rf '" + root + "/l2' '" + root + "/o4'").c_str());
  const std::string agree = agent::report_markdown(agent::aggregate(agent::load_runs({root})));
  EXPECT_NE(agree.find("None of the 1 cells of two or more seeds."), std::string::npos) << agree;
  std::system(("rm -rf '" + root + "/a2'").c_str());
  const std::string single = agent::report_markdown(agent::aggregate(agent::load_runs({root})));
  EXPECT_EQ(single.find("Seeds that disagree"), std::string::npos) << single;
}

// metrics.csv counts training episodes cumulatively; the report's training curve is the
// success rate of the episodes that ended in each interval, averaged over seeds.
TEST(Report, TrainingSuccessIsPerIntervalAndPlotted) {
  const std::string root = ::testing::TempDir() + "loadkit_report_train";
  std::system(("rm -rf '" + root + "'").c_str());
  fake_run(root + "/a", "load", 1, {0, 0, 0}, {20, 45, 45}, {2, 12, 12});
  fake_run(root + "/b", "load", 2, {0, 0, 0}, {10, 30, 50}, {0, 10, 20});
  const agent::Report r = agent::aggregate(agent::load_runs({root}));
  ASSERT_EQ(r.curves.size(), 1u);
  const agent::Curve& c = r.curves[0];
  ASSERT_EQ(c.train_mean.size(), 3u);
  EXPECT_NEAR(c.train_mean[0], (0.1 + 0.0) / 2, 1e-12);
  EXPECT_NEAR(c.train_mean[1], (0.4 + 0.5) / 2, 1e-12);
  EXPECT_NEAR(c.train_mean[2], (0.0 + 0.5) / 2, 1e-12);  // no episode ended in a's interval
  EXPECT_NEAR(c.train_se[1], std::sqrt(0.005) / std::sqrt(2.0), 1e-12);
  const agent::Plot p = agent::task_plot(r, "fill-cup", /*training=*/true);
  ASSERT_EQ(p.series.size(), 1u);
  EXPECT_NE(p.title.find("training"), std::string::npos);
  ASSERT_EQ(p.series[0].y.size(), 3u);  // no (0, 0) start point, unlike the evaluation plot
  EXPECT_NEAR(p.series[0].y[1], 0.45, 1e-12);
  EXPECT_NE(agent::curves_csv(r).find(",0.450000,0.050000\n"), std::string::npos)
      << agent::curves_csv(r);
  // counts that fall are not cumulative: refused
  fake_run(root + "/c", "oracle", 1, {0, 0}, {20, 10}, {2, 1});
  EXPECT_THROW(agent::load_runs({root + "/c"}), std::runtime_error);
}

TEST(Report, MissingOrMalformedRunsAreErrors) {
  const std::string root = ::testing::TempDir() + "loadkit_report_bad";
  std::system(("rm -rf '" + root + "' && mkdir -p '" + root + "/x'").c_str());
  EXPECT_THROW(agent::load_runs({root}), std::runtime_error);  // no runs inside
  std::ofstream(root + "/x/metrics.csv") << "nonsense\n";
  std::ofstream(root + "/x/config.txt") << "task fill-cup\nagent load\n";
  EXPECT_THROW(agent::load_runs({root + "/x"}), std::runtime_error);
}

// A mean over seeds is over one protocol: runs of one (task, agent) whose config.txt
// differs in anything but the seed, or that share a seed, are refused with the setting
// named; different agents may differ (the demo reports its oracle beside its load run).
TEST(Report, PoolsOnlyOneProtocolsRunsWithDistinctSeeds) {
  const std::string root = ::testing::TempDir() + "loadkit_report_protocols";
  auto report_of = [&](const std::string& settings_b, int seed_b) {
    std::system(("rm -rf '" + root + "'").c_str());
    fake_run(root + "/a", "load", 1, {0.2, 0.6}, {}, {}, "steps 50000\nlr 0.0001\n");
    fake_run(root + "/b", "load", seed_b, {0.4, 0.8}, {}, {}, settings_b);
    fake_run(root + "/c", "oracle", 1, {0.5, 1.0}, {}, {}, "steps 50000\nlr 1.8e-05\n");
    return agent::aggregate(agent::load_runs({root}));
  };
  auto refusal = [&](const std::string& settings_b, int seed_b) {
    try {
      report_of(settings_b, seed_b);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(report_of("steps 50000\nlr 0.0001\n", 2).curves.at(0).seeds, 2);
  EXPECT_NE(refusal("steps 50000\nlr 1.8e-05\n", 2).find("differ in lr (0.0001 vs 1.8e-05)"),
            std::string::npos);
  EXPECT_NE(refusal("steps 50000\n", 2).find("differ in lr (0.0001 vs no line)"),
            std::string::npos);
  EXPECT_NE(refusal("steps 50000\nlr 0.0001\nsil_return_bound 1\n", 2)
                .find("differ in sil_return_bound (no line vs 1)"),
            std::string::npos);
  // a run from before the visibility setting is a pixel-count run, and pools with one
  EXPECT_EQ(report_of("steps 50000\nlr 0.0001\nvisibility rendered\n", 2).curves.at(0).seeds, 2);
  EXPECT_NE(refusal("steps 50000\nlr 0.0001\nvisibility pixel-box\n", 2)
                .find("differ in visibility (rendered vs pixel-box)"),
            std::string::npos);
  // a value that reads "absent" is not a missing line
  EXPECT_NE(refusal("steps 50000\nlr 0.0001\nnote absent\n", 2)
                .find("differ in note (no line vs absent)"),
            std::string::npos);
  EXPECT_NE(refusal("steps 50000\nlr 0.0001\n", 1).find("fill-cup, load, seed 1: one run per seed"),
            std::string::npos);
}

// A row that parses but cannot be a metrics row - NaN or infinite fields, success outside
// [0, 1], counts going back, more successes than episodes, steps not increasing - is
// refused with the row in the message; the same file with a good row loads.
TEST(Report, RowsWithImpossibleValuesAreErrors) {
  const std::string root = ::testing::TempDir() + "loadkit_report_values";
  std::system(("rm -rf '" + root + "' && mkdir -p '" + root + "'").c_str());
  std::ofstream(root + "/config.txt") << "task fill-cup\nagent load\nseed 1\n";
  const std::string first = "25000,0.5,-3,10,100,20,0,0,0,0,0\n";
  auto load_with = [&](const std::string& second) {
    std::ofstream(root + "/metrics.csv") << agent::metrics_header() << first << second;
    return agent::load_runs({root});
  };
  EXPECT_DOUBLE_EQ(load_with("50000,0.75,-2,10,150,40,0,0,0,0,0\n").at(0).train_success.at(1), 0.4);
  for (const char* bad :
       {"50000,nan,-2,10,150,40,0,0,0,0,0", "50000,0.75,-2,10,nan,40,0,0,0,0,0",
        "50000,0.75,-2,10,150,nan,0,0,0,0,0", "50000,0.75,inf,10,150,40,0,0,0,0,0",
        "50000,1.5,-2,10,150,40,0,0,0,0,0", "50000,-0.1,-2,10,150,40,0,0,0,0,0",
        "50000,0.75,-2,10,90,10,0,0,0,0,0", "50000,0.75,-2,10,150,160,0,0,0,0,0",
        "25000,0.75,-2,10,150,40,0,0,0,0,0", "nan,0.75,-2,10,150,40,0,0,0,0,0"}) {
    try {
      load_with(std::string(bad) + "\n");
      ADD_FAILURE() << "accepted " << bad;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

// The Settings section: the lines every run shares, then a table of the ones they do not,
// with a run that has no line for a setting said so; runs that share every line say that.
TEST(Report, SettingsListWhatEveryRunSharesAndWhereTheyDiffer) {
  const std::string root = ::testing::TempDir() + "loadkit_report_settings";
  std::system(("rm -rf '" + root + "'").c_str());
  fake_run(root + "/a", "load", 1, {0.2}, {}, {}, "steps 50000\nlr 0.0001\n");
  fake_run(root + "/b", "load", 2, {0.4}, {}, {}, "steps 50000\nlr 0.0001\n");
  fake_run(root + "/c", "oracle", 1, {0.5}, {}, {}, "steps 50000\nlr 0.0002\ntd_target_bound 1\n");
  std::string md = agent::report_markdown(agent::aggregate(agent::load_runs({root})));
  // a config.txt without visibility or layout lines is of a run made before either existed
  EXPECT_NE(md.find("besides its task, agent and seed: `steps 50000`, `visibility rendered`, "
                    "`layout 1`.\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| task | agent | seed | lr | td_target_bound |\n"
                    "| --- | --- | --- | --- | --- |\n"
                    "| fill-cup | load | 1 | 0.0001 | no line |\n"
                    "| fill-cup | load | 2 | 0.0001 | no line |\n"
                    "| fill-cup | oracle | 1 | 0.0002 | 1 |\n"),
            std::string::npos)
      << md;
  std::system(("rm -rf '" + root + "/c'").c_str());
  md = agent::report_markdown(agent::aggregate(agent::load_runs({root})));
  EXPECT_NE(md.find("seed: `steps 50000`, `lr 0.0001`, `visibility rendered`, `layout 1`.\n\nNo "
                    "other line differs between the runs.\n"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("| task | agent | seed | lr"), std::string::npos) << md;
}

// The Compute section: each run's training wall time from its summary.txt, the finished
// runs' total, and the runs without one listed as not finished at their last row's step. A
// damaged summary, or one of another run, is refused.
TEST(Report, ComputeListsEachRunsWallTimeAndTheFinishedRunsTotal) {
  const std::string root = ::testing::TempDir() + "loadkit_report_compute";
  std::system(("rm -rf '" + root + "'").c_str());
  fake_run(root + "/a", "load", 1, {0.2, 0.6});
  fake_run(root + "/b", "load", 2, {0.4});
  fake_run(root + "/c", "oracle", 1, {0.5, 1.0});
  agent::RunSummary s;
  s.task = "fill-cup";
  s.agent = "load";
  s.preset = "compact";
  s.seed = 1;
  s.steps = 50000;
  s.episodes = 1234;
  s.max_eval_success = 0.6;
  s.final_eval_success = 0.6;
  s.updates = 12251;
  s.train_seconds = 5400;
  s.weights = 0xabcdefull;
  std::ofstream(root + "/a/summary.txt") << agent::summary_text(s);
  s.agent = "oracle";
  s.max_eval_success = s.final_eval_success = 1.0;
  s.train_seconds = 1800;
  std::ofstream(root + "/c/summary.txt") << agent::summary_text(s);
  const agent::Report r = agent::aggregate(agent::load_runs({root}));
  ASSERT_EQ(r.runs.size(), 3u);
  EXPECT_TRUE(r.runs[0].summary.has_value());
  EXPECT_FALSE(r.runs[1].summary.has_value());
  const std::string md = agent::report_markdown(r);
  EXPECT_NE(md.find("| fill-cup | load | 1 | 50,000 | 1,234 | 12,251 | 5,400 s | "
                    "0000000000abcdef |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| fill-cup | load | 2 | 25,000 (not finished) | - | - | - | - |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("Total: 2 finished runs, 7,200 s (2.0 h) of training wall time; 1 not "
                    "finished."),
            std::string::npos)
      << md;
  // a summary of another seed, then a damaged one
  s.seed = 2;
  std::ofstream(root + "/c/summary.txt") << agent::summary_text(s);
  try {
    agent::load_runs({root});
    ADD_FAILURE() << "a summary of another run was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is of another run (fill-cup oracle seed 2)"),
              std::string::npos)
        << e.what();
  }
  std::ofstream(root + "/c/summary.txt") << "done: task fill-cup\n";
  try {
    agent::load_runs({root});
    ADD_FAILURE() << "a damaged summary was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("c/summary.txt: not a run summary"), std::string::npos)
        << e.what();
  }
}

}  // namespace
