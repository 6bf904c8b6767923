// `loadkit sweep plan`: writes a sweep's manifest.tsv and sweep.sbatch (agent/sweep_manifest.h).
//
//   loadkit sweep plan --tasks toast-bread,fill-cup --agents load,aodqn,oracle --seeds 1-2
//                      --steps 500000 --preset compact --sil-bound --out sweeps/results
//
// Every train flag given is passed to every cell's train command. Planning into a directory
// that holds a sweep of the same settings writes nothing; of other settings, is refused in
// one line. Nothing is written unless every cell's command is one train accepts.
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "agent/agents.h"
#include "agent/serialize.h"
#include "agent/sweep_status.h"
#include "cli/commands.h"
#include "cli/sweep_cells.h"

namespace cli {

namespace {

bool exists(const std::string& p) {
  struct stat sb;
  return stat(p.c_str(), &sb) == 0;
}

// mkdir -p, with a one-line error naming the directory that could not be made
void make_dirs(const std::string& dir) {
  std::string p;
  for (std::size_t i = 0; i <= dir.size(); ++i) {
    if (i == dir.size() || (dir[i] == '/' && i > 0)) {
      p = dir.substr(0, i);
      if (mkdir(p.c_str(), 0755) != 0 && errno != EEXIST)
        throw Error("cannot create " + p + ": " + std::strerror(errno));
      struct stat sb;
      if (stat(p.c_str(), &sb) != 0 || !S_ISDIR(sb.st_mode))
        throw Error("cannot create " + dir + ": " + p + " is not a directory");
    }
  }
}

void write_or_clean(const std::string& path, const std::string& text) {
  try {
    agent::write_file_atomic(path, text);
  } catch (const std::exception&) {
    std::remove((path + ".tmp").c_str());
    throw Error("cannot write " + path + " (is the directory writable and the disk not full?)");
  }
}

std::string base_name(std::string dir) {
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  const std::size_t s = dir.rfind('/');
  return s == std::string::npos ? dir : dir.substr(s + 1);
}

std::vector<std::string> expand_tasks(const std::string& text) {
  if (text == "all") {
    std::vector<std::string> all;
    for (int t = 0; t < kitchen::kNumTasks; ++t)
      all.push_back(kitchen::task_slug(static_cast<kitchen::TaskId>(t)));
    return all;
  }
  std::vector<std::string> names = agent::parse_name_list(text, "task");
  for (const std::string& n : names) parse_task_or_throw(n, /*allow_all=*/true);
  return names;
}

std::vector<std::string> expand_agents(const std::string& text) {
  if (text == "all") {
    std::vector<std::string> all;
    for (int a = 0; a < agent::kNumAgents; ++a)
      all.push_back(agent::agent_spec(static_cast<agent::AgentId>(a)).slug);
    return all;
  }
  std::vector<std::string> names = agent::parse_name_list(text, "agent");
  agent::AgentSpec s;
  for (const std::string& n : names)
    if (!agent::parse_agent(n, &s))
      throw Error("unknown agent '" + n + "' (expected all or one of: " + agent::agent_list() +
                  ")");
  return names;
}

}  // namespace

void add_sweep_plan_command(CLI::App& sweep) {
  auto* cmd = sweep.add_subcommand("plan", "Write a sweep's manifest.tsv and sweep.sbatch");
  struct Opts {
    std::string tasks, agents, seeds, out;
    agent::TrainConfig c;  // parsed only to register the flags; each cell re-parses its own
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--tasks", o->tasks, "Task slugs, comma-separated, or all")->required();
  cmd->add_option("--agents", o->agents, "Agent slugs, comma-separated, or all")->required();
  cmd->add_option("--seeds", o->seeds, "Seeds: 1-5, 1,3,7 or 2-3,9")->required();
  cmd->add_option("--out", o->out, "Sweep directory (e.g. sweeps/NAME)")->required();
  // the train flags every cell's command carries: those of `loadkit train` but the cell's own
  const std::size_t before = cmd->get_options().size();
  add_train_config_options(cmd, o->c);
  add_train_budget_options(cmd, o->c);
  for (const char* own : {"--task", "--agent", "--seed"}) cmd->remove_option(cmd->get_option(own));
  std::vector<const CLI::Option*> train_flags;
  const std::vector<CLI::Option*> all = cmd->get_options();
  train_flags.assign(all.begin() + static_cast<long>(before), all.end());
  cmd->callback([o, train_flags] {
    agent::SweepSpec spec;
    spec.tasks = expand_tasks(o->tasks);
    spec.agents = expand_agents(o->agents);
    spec.seeds = agent::parse_seed_list(o->seeds);
    // in registration order, so the order they were typed in does not change the manifest
    for (const CLI::Option* f : train_flags) {
      if (f->count() == 0) continue;
      if (f->get_expected_min() == 0) {  // a flag: --x, or its negation --no-x
        const std::string v = f->results().empty() ? "true" : f->results().back();
        const bool on = v == "true" || v == "1";
        spec.train_args.push_back(on ? f->get_name() : "--no-" + f->get_name().substr(2));
        continue;
      }
      spec.train_args.push_back(f->get_name());
      spec.train_args.push_back(f->results().back());
    }
    std::vector<agent::SweepCell> cells = agent::plan_cells(spec);
    fill_cell_configs(cells, "");  // every command as train parses and validates it
    const std::string& dir = o->out;
    const std::string manifest = dir + "/manifest.tsv";
    if (exists(manifest)) {
      const std::vector<agent::SweepCell> have = load_sweep(dir);
      std::string diff;
      if (have.size() != cells.size())
        diff = "it has " + std::to_string(have.size()) + " cells, this plan " +
               std::to_string(cells.size());
      for (std::size_t i = 0; diff.empty() && i < cells.size(); ++i)
        if (have[i].run_dir != cells[i].run_dir)
          diff = "its cell " + std::to_string(i) + " is " + have[i].run_dir + ", this plan's " +
                 cells[i].run_dir;
        else if (have[i].expected_config != cells[i].expected_config)
          diff =
              "cell " + std::to_string(i) + " (" + cells[i].run_dir + ") has other train settings";
      if (!diff.empty())
        throw Error(dir + " already holds a sweep with other settings (" + diff +
                    "): plan into another directory");
      std::printf("%s already holds this sweep (%zu cells, same settings): nothing written\n",
                  dir.c_str(), cells.size());
      return;
    }
    const std::string loadkit = loadkit_binary();
    if (!agent::is_safe_token(loadkit))
      throw Error("the loadkit binary's path '" + loadkit +
                  "' has characters sweep.sbatch cannot hold (allowed: letters, digits, ._+-=,:/)");
    make_dirs(dir + "/logs");
    for (const agent::SweepCell& c : cells) agent::check_cell_dir(dir, c);
    // the manifest last: a directory has one only when the plan is complete
    const std::string sbatch = dir + "/sweep.sbatch";
    write_or_clean(sbatch, agent::sbatch_text("loadkit-" + base_name(dir), loadkit));
    chmod(sbatch.c_str(), 0755);
    try {
      write_or_clean(manifest, agent::manifest_text(cells));
    } catch (const Error&) {
      std::remove(sbatch.c_str());
      throw;
    }
    std::printf(
        "planned %zu cells (%zu tasks x %zu agents x %zu seeds) -> %s, %s\n"
        "run them with: loadkit sweep run %s   (or on Slurm: loadkit sweep slurm %s)\n",
        cells.size(), spec.tasks.size(), spec.agents.size(), spec.seeds.size(), manifest.c_str(),
        sbatch.c_str(), dir.c_str(), dir.c_str());
  });
}

}  // namespace cli
