#include "agent/report.h"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "agent/agents.h"
#include "agent/metrics.h"
#include "agent/paper_results.h"
#include "agent/run_text.h"
#include "engine/fingerprint.h"

namespace agent {

namespace {

bool is_file(const std::string& p) {
  struct stat sb;
  return stat(p.c_str(), &sb) == 0 && S_ISREG(sb.st_mode);
}

// config.txt keys added after the first runs, with the value every run before them had
const std::pair<const char*, const char*> kSettingsBeforeTheyWereRecorded[] = {
    {"visibility", "rendered"}, {"layout", "1"}};

RunRecord read_run(const std::string& dir) {
  RunRecord r;
  r.dir = dir;
  // config.txt and metrics.csv are checked whole (agent/run_text.h, agent/metrics.h): a
  // damaged file is refused in one line naming its line and field, never tabulated
  std::vector<ConfigEntry> cfg;
  try {
    cfg = read_config_text(dir + "/config.txt");
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("report: ") + e.what());
  }
  for (const ConfigEntry& e : cfg) {
    if (e.key == "task")
      r.task = e.value;
    else if (e.key == "agent")
      r.agent = e.value;
    else if (e.key == "seed")
      parse_u64(e.value, &r.seed);  // checked by read_config_text
    else if (e.key == "protocol")
      continue;  // a name for the settings below: runs pool by the values they ran with
    else
      r.settings.emplace_back(e.key, e.value);
  }
  // a run recorded before a setting existed ran with the one value there was: it pools with
  // runs that say so (listed by the pixel count, in the first layout)
  for (const auto& [key, value] : kSettingsBeforeTheyWereRecorded) {
    bool has = false;
    for (const auto& kv : r.settings) has |= kv.first == key;
    if (!has) r.settings.emplace_back(key, value);
  }
  std::vector<MetricsRow> rows;
  try {
    rows = read_metrics(dir + "/metrics.csv");
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("report: ") + e.what());
  }
  std::uint64_t episodes_before = 0, successes_before = 0;
  for (const MetricsRow& row : rows) {
    r.step.push_back(static_cast<double>(row.step));
    r.success.push_back(row.eval_success);
    r.ret.push_back(row.eval_return);
    const double ended = static_cast<double>(row.train_episodes - episodes_before);
    r.train_success.push_back(
        ended > 0 ? static_cast<double>(row.train_successes - successes_before) / ended : 0.0);
    episodes_before = row.train_episodes;
    successes_before = row.train_successes;
  }
  const std::string summary = dir + "/summary.txt";
  if (is_file(summary)) {
    try {
      r.summary = read_summary(summary);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string("report: ") + e.what());
    }
    const RunSummary& s = *r.summary;
    if (s.task != r.task || s.agent != r.agent || s.seed != r.seed)
      throw std::runtime_error("report: " + summary + " is of another run (" + s.task + " " +
                               s.agent + " seed " + std::to_string(s.seed) + ")");
  }
  return r;
}

int agent_order(const std::string& slug) {
  AgentSpec s;
  return parse_agent(slug, &s) ? static_cast<int>(s.id) : 100;
}

double trapezoid(const std::vector<double>& x, const std::vector<double>& y, double x_end) {
  double a = 0;
  for (std::size_t i = 0; i + 1 < x.size() && x[i + 1] <= x_end; ++i)
    a += 0.5 * (y[i] + y[i + 1]) * (x[i + 1] - x[i]);
  return a;
}

// The area under a curve from (0, 0) to its last step, over that step: the mean success.
double auc_from_zero(std::vector<double> x, std::vector<double> y) {
  if (x.empty() || x.back() <= 0) return 0.0;
  x.insert(x.begin(), 0.0);
  y.insert(y.begin(), 0.0);
  return trapezoid(x, y, x.back()) / x.back();
}

// Mean and standard error (sd / sqrt(n), 0 for one value) of the seeds' values.
std::pair<double, double> mean_se(const std::vector<double>& v) {
  double mean = 0;
  for (double x : v) mean += x;
  mean /= v.size();
  double var = 0;
  for (double x : v) var += (x - mean) * (x - mean);
  const double se = v.size() > 1 ? std::sqrt(var / (v.size() - 1)) / std::sqrt(v.size()) : 0.0;
  return {mean, se};
}

// A run's value of a config.txt key; none when it has no such line (a missing line differs
// from every value, whatever the value says).
std::optional<std::string> setting_value(const RunRecord& r, const std::string& key) {
  for (const auto& [k, v] : r.settings)
    if (k == key) return v;
  return std::nullopt;
}
std::string shown(const std::optional<std::string>& v) {
  return v ? *v : std::string("no line");
}

// The first setting in which b differs from a ("" when none), as "KEY (A vs B)".
std::string first_difference(const RunRecord& a, const RunRecord& b) {
  for (const RunRecord* r : {&a, &b})
    for (const auto& kv : r->settings) {
      const std::optional<std::string> va = setting_value(a, kv.first),
                                       vb = setting_value(b, kv.first);
      if (va != vb) return kv.first + " (" + shown(va) + " vs " + shown(vb) + ")";
    }
  return "";
}

// One protocol per (task, agent): equal settings, distinct seeds.
void check_pooled(const std::vector<const RunRecord*>& rs) {
  for (std::size_t i = 1; i < rs.size(); ++i) {
    const RunRecord& a = *rs[0];
    const RunRecord& b = *rs[i];
    const std::string d = first_difference(a, b);
    if (!d.empty())
      throw std::runtime_error("report: " + a.dir + " and " + b.dir + " (" + a.task + ", " +
                               a.agent + ") differ in " + d +
                               ": report each protocol's runs on their own");
    for (std::size_t j = 0; j < i; ++j)
      if (rs[j]->seed == b.seed)
        throw std::runtime_error("report: " + rs[j]->dir + " and " + b.dir + " are both " + a.task +
                                 ", " + a.agent + ", seed " + std::to_string(b.seed) +
                                 ": one run per seed");
  }
}

std::string label_of(const std::string& slug) {
  AgentSpec s;
  return parse_agent(slug, &s) ? s.label : slug;
}

// "to 175K" (or "to 1300" off the thousands): where a pooled or compared curve ends.
std::string to_step(double step) {
  char b[64];
  if (std::fmod(step, 1000.0) == 0)
    std::snprintf(b, sizeof b, "to %.0fK", step / 1000);
  else
    std::snprintf(b, sizeof b, "to %.0f", step);
  return b;
}

}  // namespace

std::vector<RunRecord> load_runs(const std::vector<std::string>& paths) {
  std::vector<RunRecord> out;
  for (const std::string& p : paths) {
    if (is_file(p + "/metrics.csv")) {
      out.push_back(read_run(p));
      continue;
    }
    DIR* d = opendir(p.c_str());
    if (d == nullptr) throw std::runtime_error("report: cannot read " + p);
    std::vector<std::string> names;
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n != "." && n != ".." && is_file(p + "/" + n + "/metrics.csv")) names.push_back(n);
    }
    closedir(d);
    std::sort(names.begin(), names.end());
    for (const std::string& n : names) out.push_back(read_run(p + "/" + n));
  }
  if (out.empty()) throw std::runtime_error("report: no runs (directories with metrics.csv) found");
  return out;
}

Report aggregate(const std::vector<RunRecord>& runs) {
  std::map<std::pair<std::string, int>, std::vector<const RunRecord*>> groups;
  std::map<std::pair<std::string, int>, std::string> slugs;
  for (const RunRecord& r : runs) {
    groups[{r.task, agent_order(r.agent)}].push_back(&r);
    slugs[{r.task, agent_order(r.agent)}] = r.agent;
  }
  Report rep;
  for (const auto& [key, rs] : groups) {
    check_pooled(rs);
    Curve c;
    c.task = key.first;
    c.agent = slugs[key];
    c.seeds = static_cast<int>(rs.size());
    std::vector<std::vector<double>> own(rs.size());  // each seed's values at c.step
    // the steps every seed has reached
    for (std::size_t i = 0; i < rs[0]->step.size(); ++i) {
      const double s = rs[0]->step[i];
      std::vector<double> v, t;
      for (const RunRecord* r : rs) {
        const auto it = std::find(r->step.begin(), r->step.end(), s);
        if (it == r->step.end()) continue;
        v.push_back(r->success[it - r->step.begin()]);
        t.push_back(r->train_success[it - r->step.begin()]);
      }
      if (v.size() != rs.size()) continue;
      for (std::size_t j = 0; j < rs.size(); ++j) own[j].push_back(v[j]);
      const auto [mean, se] = mean_se(v);
      const auto [train_mean, train_se] = mean_se(t);
      c.step.push_back(s);
      c.mean.push_back(mean);
      c.se.push_back(se);
      c.train_mean.push_back(train_mean);
      c.train_se.push_back(train_se);
      if (mean > c.max_mean || c.step.size() == 1) c.max_mean = mean, c.max_se = se;
    }
    for (const RunRecord* r : rs)
      c.seed_went_further |= !c.step.empty() && !r->step.empty() && r->step.back() > c.step.back();
    for (std::size_t j = 0; j < rs.size(); ++j) {
      c.seed.push_back(rs[j]->seed);
      c.seed_max.push_back(own[j].empty() ? 0.0 : *std::max_element(own[j].begin(), own[j].end()));
      c.seed_auc.push_back(auc_from_zero(c.step, own[j]));
    }
    rep.curves.push_back(c);
    if (std::find(rep.tasks.begin(), rep.tasks.end(), c.task) == rep.tasks.end())
      rep.tasks.push_back(c.task);
  }
  rep.runs = runs;
  std::sort(rep.runs.begin(), rep.runs.end(), [](const RunRecord& a, const RunRecord& b) {
    return std::make_tuple(a.task, agent_order(a.agent), a.seed) <
           std::make_tuple(b.task, agent_order(b.agent), b.seed);
  });
  // % of the oracle's AUC, both from step 0 (success 0 before learning) to the shorter end
  for (Curve& c : rep.curves) {
    const Curve* oracle = nullptr;
    for (const Curve& o : rep.curves)
      if (o.task == c.task && o.agent == "oracle") oracle = &o;
    std::vector<double> x = c.step, y = c.mean;
    x.insert(x.begin(), 0.0);
    y.insert(y.begin(), 0.0);
    const double end = c.step.empty() ? 0.0 : c.step.back();
    c.auc = auc_from_zero(c.step, c.mean);
    if (oracle == nullptr || oracle->step.empty() || c.step.empty()) continue;
    std::vector<double> ox = oracle->step, oy = oracle->mean;
    ox.insert(ox.begin(), 0.0);
    oy.insert(oy.begin(), 0.0);
    const double common = std::min(end, oracle->step.back());
    const double oa = trapezoid(ox, oy, common), ca = trapezoid(x, y, common);
    if (oa > 0) {
      c.oracle_auc_pct = 100.0 * ca / oa;
      c.oracle_auc_to = common;
    }
  }
  return rep;
}

namespace {

// Per task, the agent other than the oracle whose AUC comes closest to the oracle's (every
// agent tied at the highest % is named), and on how many of the tasks it was compared on
// each agent is closest: the paper's sample-efficiency claim is "closest to the oracle on
// k of 8 tasks".
std::string closest_to_oracle(const Report& r) {
  struct Tally {
    std::string agent;
    int closest = 0, compared = 0;
  };
  std::vector<Tally> tally;
  const auto of = [&](const std::string& a) -> Tally& {
    for (Tally& x : tally)
      if (x.agent == a) return x;
    tally.push_back({a, 0, 0});
    return tally.back();
  };
  std::ostringstream o;
  char b[160];
  bool any = false;
  for (const std::string& t : r.tasks) {
    double best = -1;
    for (const Curve& c : r.curves)
      if (c.task == t && c.agent != "oracle") best = std::max(best, c.oracle_auc_pct);
    if (best < 0) continue;
    if (!any)
      o << "\n## Closest to the oracle\n\nPer task, the agent other than the oracle with the "
           "highest % of oracle AUC:\n\n| task | closest | % of oracle AUC |\n| --- | --- | "
           "--- |\n";
    any = true;
    std::string names;
    for (const Curve& c : r.curves) {
      if (c.task != t || c.agent == "oracle" || c.oracle_auc_pct < 0) continue;
      Tally& x = of(c.agent);
      ++x.compared;
      if (c.oracle_auc_pct != best) continue;
      ++x.closest;
      names += (names.empty() ? "" : ", ") + c.agent;
    }
    std::snprintf(b, sizeof b, "| %s | %s | %.1f |\n", t.c_str(), names.c_str(), best);
    o << b;
  }
  if (!any) return "";
  std::sort(tally.begin(), tally.end(), [](const Tally& x, const Tally& y) {
    return agent_order(x.agent) < agent_order(y.agent);
  });
  o << "\nClosest on:";
  for (std::size_t i = 0; i < tally.size(); ++i) {
    std::snprintf(b, sizeof b, "%s %s %d of %d", i ? ";" : "", tally[i].agent.c_str(),
                  tally[i].closest, tally[i].compared);
    o << b;
  }
  o << " tasks it was compared on (a tie counts for each agent tied).\n";
  return o.str();
}

// The cells of two or more seeds whose seeds differ by more than kSeedDisagreement in max
// success or AUC, each seed's figures beside them.
std::string seeds_that_disagree(const Report& r) {
  std::ostringstream o;
  char b[64];
  int pooled = 0, listed = 0;
  const auto spread = [](const std::vector<double>& v) {
    return *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end());
  };
  const auto percents = [&b](const std::vector<double>& v) {
    std::string s;
    for (double x : v) {
      std::snprintf(b, sizeof b, "%s%.1f", s.empty() ? "" : ", ", 100 * x);
      s += b;
    }
    return s;
  };
  std::string rows;
  for (const Curve& c : r.curves) {
    if (c.seeds < 2) continue;
    ++pooled;
    if (spread(c.seed_max) <= kSeedDisagreement && spread(c.seed_auc) <= kSeedDisagreement)
      continue;
    ++listed;
    std::string seeds;
    for (std::uint64_t s : c.seed) seeds += (seeds.empty() ? "" : ", ") + std::to_string(s);
    rows += "| " + c.task + " | " + c.agent + " | " + seeds + " | " + percents(c.seed_max) + " | " +
            percents(c.seed_auc) + " |\n";
  }
  if (pooled == 0) return "";
  o << "\n## Seeds that disagree\n\nCells whose seeds differ by more than "
    << static_cast<int>(100 * kSeedDisagreement + 0.5)
    << " points in max success or in AUC (each seed on the steps every seed reached): the "
       "cells that get seeds 3-5. ";
  if (listed == 0) {
    o << "None of the " << pooled << " cells of two or more seeds.\n";
    return o.str();
  }
  o << listed << " of the " << pooled << " cells of two or more seeds:\n\n| task | agent | "
    << "seeds | max success per seed (%) | AUC per seed (%) |\n| --- | --- | --- | --- | --- |\n"
    << rows;
  return o.str();
}

// n with a comma every three digits ("23,112").
std::string grouped(std::uint64_t n) {
  std::string s = std::to_string(n);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3)
    s.insert(static_cast<std::size_t>(i), ",");
  return s;
}

// The config.txt lines every run shares, and per run the ones they do not. A report pools
// seeds of one setting only, but puts cells of different settings side by side (a task run
// with a lever beside one without), and whoever compares the cells must see that.
std::string settings_section(const Report& r) {
  if (r.runs.empty()) return "";
  std::vector<std::string> keys;  // in the order the runs list them
  for (const RunRecord& c : r.runs)
    for (const auto& kv : c.settings)
      if (std::find(keys.begin(), keys.end(), kv.first) == keys.end()) keys.push_back(kv.first);
  std::vector<std::string> shared, differing;
  for (const std::string& k : keys) {
    bool same = true;
    for (const RunRecord& c : r.runs)
      same = same && setting_value(c, k) == setting_value(r.runs[0], k);
    if (same)
      shared.push_back(k + " " + *setting_value(r.runs[0], k));
    else
      differing.push_back(k);
  }
  std::ostringstream o;
  o << "\n## Settings\n\nEvery run's config.txt has, besides its task, agent and seed:";
  for (std::size_t i = 0; i < shared.size(); ++i) o << (i == 0 ? " `" : ", `") << shared[i] << "`";
  if (shared.empty()) o << " no other line";
  o << ".\n";
  if (differing.empty()) {
    o << "\nNo other line differs between the runs.\n";
    return o.str();
  }
  o << "\nThe lines that differ (\"no line\": the run's config.txt has none, which for a "
       "setting added later means it was off):\n\n| task | agent | seed |";
  for (const std::string& k : differing) o << " " << k << " |";
  o << "\n| --- | --- | --- |";
  for (std::size_t i = 0; i < differing.size(); ++i) o << " --- |";
  o << "\n";
  for (const RunRecord& c : r.runs) {
    o << "| " << c.task << " | " << c.agent << " | " << c.seed << " |";
    for (const std::string& k : differing) o << " " << shown(setting_value(c, k)) << " |";
    o << "\n";
  }
  return o.str();
}

// Each run's training wall time (summary.txt) and the total of the finished runs.
std::string compute_section(const Report& r) {
  std::ostringstream o;
  o << "\n## Compute\n\nTraining wall time of each run, from its summary.txt: the training "
       "steps and updates, evaluations and checkpoints not counted. A run without one has not "
       "finished its budget and is not in the total.\n\n"
       "| task | agent | seed | steps | training episodes | updates | training wall time | "
       "weights |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  double total = 0;
  int finished = 0, running = 0;
  for (const RunRecord& c : r.runs) {
    o << "| " << c.task << " | " << c.agent << " | " << c.seed << " | ";
    if (!c.summary) {
      o << grouped(static_cast<std::uint64_t>(c.step.empty() ? 0.0 : c.step.back()))
        << " (not finished) | - | - | - | - |\n";
      ++running;
      continue;
    }
    const RunSummary& s = *c.summary;
    o << grouped(s.steps) << " | " << grouped(s.episodes) << " | " << grouped(s.updates) << " | "
      << grouped(static_cast<std::uint64_t>(s.train_seconds)) << " s | " << engine::hex64(s.weights)
      << " |\n";
    total += s.train_seconds;
    ++finished;
  }
  char b[160];
  std::snprintf(b, sizeof b, "\nTotal: %d finished runs, %s s (%.1f h) of training wall time",
                finished, grouped(static_cast<std::uint64_t>(total)).c_str(), total / 3600.0);
  o << b;
  if (running > 0) o << "; " << running << " not finished";
  o << ".\n";
  return o.str();
}

}  // namespace

std::string report_markdown(const Report& r) {
  std::ostringstream o;
  char b[128];
  o << "# loadkit report\n\nEvaluation success rate (epsilon 0.1) per (task, agent): mean over "
       "seeds, standard error = sd / sqrt(seeds). AUC runs from step 0 (success 0) to the last "
       "evaluation every seed reached; \"% of oracle AUC\" compares on the steps both reached "
       "(\"to STEP\" when the oracle's curve ends first). "
       "plot_TASK is the evaluation curve (the network frozen); plot_TASK_training is the "
       "success rate of the training episodes that ended in each interval (epsilon-greedy, "
       "the network updated as they run); curves.csv has both.\n\n";
  o << "## Max success rate (%), Table 3 layout\n\n| agent |";
  for (const std::string& t : r.tasks) o << " " << t << " |";
  o << "\n| --- |";
  for (std::size_t i = 0; i < r.tasks.size(); ++i) o << " --- |";
  o << "\n";
  std::vector<std::string> agents;
  for (const Curve& c : r.curves)
    if (std::find(agents.begin(), agents.end(), c.agent) == agents.end()) agents.push_back(c.agent);
  std::sort(agents.begin(), agents.end(), [](const std::string& a, const std::string& b) {
    return agent_order(a) < agent_order(b);
  });
  for (const std::string& a : agents) {
    o << "| " << label_of(a) << " (`" << a << "`) |";
    for (const std::string& t : r.tasks) {
      const Curve* c = nullptr;
      for (const Curve& x : r.curves)
        if (x.task == t && x.agent == a) c = &x;
      if (c == nullptr) {
        o << " - |";
      } else {
        std::snprintf(b, sizeof b, " %.1f ± %.1f (%d", 100 * c->max_mean, 100 * c->max_se,
                      c->seeds);
        o << b;
        // seeds in progress: the pooled maximum covers only the steps every seed reached
        if (c->seed_went_further) o << ", " << to_step(c->step.back());
        o << ")";
        double pm, pse;
        if (paper_max_success(t, a, &pm, &pse)) {
          std::snprintf(b, sizeof b, "; paper %.1f ± %.1f", pm, pse);
          o << b;
        }
        o << " |";
      }
    }
    o << "\n";
  }
  o << "\n(value ± s.e. (seeds); \"to STEP\": a seed has gone further, and the cell pools the "
       "steps every seed reached, to STEP; \"paper\": the paper's Table 3 cell, mean ± s.e. "
       "over its seeds)\n\n## Sample efficiency\n\n| task | agent | seeds | "
       "last step | mean AUC | % of oracle AUC |\n| --- | --- | --- | --- | --- | --- |\n";
  for (const Curve& c : r.curves) {
    std::snprintf(b, sizeof b, "| %s | %s | %d | %.0f | %.3f | ", c.task.c_str(), c.agent.c_str(),
                  c.seeds, c.step.empty() ? 0.0 : c.step.back(), c.auc);
    o << b;
    if (c.oracle_auc_pct >= 0) {
      std::snprintf(b, sizeof b, "%.1f", c.oracle_auc_pct);
      o << b;
      // the oracle's curve ends first: the ratio covers only its steps, and says so
      if (c.oracle_auc_to < c.step.back()) o << " (" << to_step(c.oracle_auc_to) << ")";
      o << " |\n";
    } else {
      o << "n/a |\n";
    }
  }
  o << closest_to_oracle(r);
  o << seeds_that_disagree(r);
  o << settings_section(r);
  o << compute_section(r);
  return o.str();
}

std::string curves_csv(const Report& r) {
  std::ostringstream o;
  o << "task,agent,seeds,step,mean_success,se_success,mean_train_success,se_train_success\n";
  char b[320];
  for (const Curve& c : r.curves)
    for (std::size_t i = 0; i < c.step.size(); ++i) {
      std::snprintf(b, sizeof b, "%s,%s,%d,%.0f,%.6f,%.6f,%.6f,%.6f\n", c.task.c_str(),
                    c.agent.c_str(), c.seeds, c.step[i], c.mean[i], c.se[i], c.train_mean[i],
                    c.train_se[i]);
      o << b;
    }
  return o.str();
}

Plot task_plot(const Report& r, const std::string& task, bool training) {
  Plot p;
  p.title = task + (training ? " - training-episode success per interval (mean, s.e. band)"
                             : " - eval success rate (mean, s.e. band)");
  p.x_label = "environment frames";
  p.y_label = "success";
  for (const Curve& c : r.curves) {
    if (c.task != task) continue;
    Series s;
    s.label = c.agent + " (" + std::to_string(c.seeds) + ")";
    // the paper's Figure 3 colours where it has them: LOAD red, no auxiliary task grey,
    // oracle black; the others follow the palette
    static const int kByAgent[kNumAgents] = {1, 0, 3, 2, 4, 5, 6, 7, 8};
    const int id = agent_order(c.agent);
    s.color = id < kNumAgents ? kByAgent[id] : -1;
    s.x = c.step;
    s.y = training ? c.train_mean : c.mean;
    s.se = training ? c.train_se : c.se;
    if (!training) {  // the paper's curves start at (0, 0); a training rate has no such point
      s.x.insert(s.x.begin(), 0.0);
      s.y.insert(s.y.begin(), 0.0);
      s.se.insert(s.se.begin(), 0.0);
    }
    p.series.push_back(s);
  }
  return p;
}

}  // namespace agent
