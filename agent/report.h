// Aggregation of training runs: per (task, agent) mean +- standard error of the evaluation
// success rate over seeds, % of the oracle's success-rate AUC, the max-success table in the
// layout of the paper's Table 3 (agents as rows, tasks as columns), the settings the runs
// share and those in which they differ, the cells whose seeds disagree, and each run's
// training wall time with their total.
//
//   std::vector<agent::RunRecord> runs = agent::load_runs({"runs/"});   // dirs or parents
//   agent::Report r = agent::aggregate(runs);
//   std::string md = agent::report_markdown(r);        // tables + how they were computed
//   agent::Plot p = agent::task_plot(r, "fill-cup");   // one line per agent (agent/plot.h)
//   agent::Plot t = agent::task_plot(r, "fill-cup", /*training=*/true);
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "agent/plot.h"
#include "agent/run_summary.h"

namespace agent {

struct RunRecord {
  std::string dir, task, agent;
  std::uint64_t seed = 0;
  // config.txt's other "key value" lines in file order: the run's protocol. aggregate()
  // pools only runs whose settings are equal, so seeds of different protocols never mix.
  std::vector<std::pair<std::string, std::string>> settings;
  std::vector<double> step, success, ret;
  // success rate of the training episodes that ended in each evaluation interval (from the
  // cumulative train_episodes / train_successes columns; 0 when none ended)
  std::vector<double> train_success;
  // summary.txt (checked whole): present once the run has trained its whole budget
  std::optional<RunSummary> summary;
};

struct Curve {
  std::string task, agent;
  int seeds = 0;
  std::vector<double> step, mean, se;        // over seeds, at the steps all seeds reached
  std::vector<double> train_mean, train_se;  // the same for RunRecord::train_success
  double auc = 0;                            // trapezoid of the mean over step / last step
  double max_mean = 0, max_se = 0;           // best evaluation of the seed mean (and its s.e.)
  bool seed_went_further = false;            // some seed has rows past step.back()
  double oracle_auc_pct = -1;                // 100 * auc / oracle's auc on the same steps; -1 n/a
  double oracle_auc_to = 0;                  // the last of those steps (the shorter curve's end)
  // each seed's own max and AUC on the same steps, in seed order: where seeds disagree
  std::vector<std::uint64_t> seed;
  std::vector<double> seed_max, seed_auc;
};

// Seeds of one cell whose max success or AUC differ by more than this (10 points) are
// the cells the paper's matrix gives seeds 3-5.
inline constexpr double kSeedDisagreement = 0.10;

struct Report {
  std::vector<Curve> curves;  // sorted by task, then agent slug order
  std::vector<std::string> tasks;
  std::vector<RunRecord> runs;  // every run as read, by task, agent slug order, seed
};

// Each path is a run directory (has metrics.csv + config.txt) or a directory whose
// subdirectories are runs (read in sorted name order). Throws on unreadable runs.
std::vector<RunRecord> load_runs(const std::vector<std::string>& paths);
// Throws when two runs of one (task, agent) differ in a setting other than the seed, or
// share a seed: a mean over seeds is only a mean over one protocol's independent runs.
Report aggregate(const std::vector<RunRecord>& runs);
std::string report_markdown(const Report& r);
std::string curves_csv(const Report& r);
// One line per agent of the task: the evaluation curves (the paper's Figure 3), or with
// `training` the training episodes' success per interval (epsilon-greedy while learning).
Plot task_plot(const Report& r, const std::string& task, bool training = false);

}  // namespace agent
