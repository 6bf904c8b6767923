// `loadkit report`: aggregate runs into tables (markdown), curves.csv and one plot per task.
//
//   loadkit report runs/ [--out runs/report]
//
// Each argument is a run directory or a directory of runs. Writes report.md, curves.csv,
// plot_TASK.{png,svg} (evaluation, the paper's Figure 3) and plot_TASK_training.{png,svg}
// (training episodes' success per evaluation interval) into --out (default: FIRST/report).
#include <sys/stat.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "agent/report.h"
#include "agent/serialize.h"
#include "cli/commands.h"
#include "cli/png_write.h"

namespace cli {

void add_report_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("report", "Tables and plots from training runs");
  struct Opts {
    std::vector<std::string> paths;
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("runs", o->paths, "Run directories or directories of runs")->required();
  cmd->add_option("--out", o->out, "Output directory (default FIRST/report)")->check(non_empty());
  cmd->callback([o] {
    const std::vector<agent::RunRecord> runs = agent::load_runs(o->paths);
    const agent::Report r = agent::aggregate(runs);
    std::string out = o->out.empty() ? o->paths[0] + "/report" : o->out;
    mkdir(out.c_str(), 0755);
    agent::write_file_atomic(out + "/report.md", agent::report_markdown(r));
    agent::write_file_atomic(out + "/curves.csv", agent::curves_csv(r));
    for (const std::string& t : r.tasks)
      for (const bool training : {false, true}) {
        const agent::Plot p = agent::task_plot(r, t, training);
        const std::string name = out + "/plot_" + t + (training ? "_training" : "");
        const int w = 900, h = 520;
        const std::vector<std::uint8_t> rgb = agent::render_plot(p, w, h);
        write_png(name + ".png", rgb.data(), w, h, 3);
        agent::write_file_atomic(name + ".svg", agent::plot_svg(p, w, h));
      }
    std::printf(
        "%zu runs, %zu (task, agent) groups -> %s/report.md, %s/curves.csv, %s/plot_*.png\n",
        runs.size(), r.curves.size(), out.c_str(), out.c_str(), out.c_str());
  });
}

}  // namespace cli
