// A sweep: the task x agent x seed matrix of training runs, planned once into a directory
// whose manifest.tsv lists one cell per line (index, task, agent, seed, run directory, the
// full train command) and whose sweep.sbatch runs one cell per Slurm array task.
//
//   agent::SweepSpec s;  s.tasks = {"fill-cup"};  s.agents = {"load", "oracle"};
//   s.seeds = agent::parse_seed_list("1-3");  s.train_args = {"--preset", "tiny"};
//   std::vector<agent::SweepCell> cells = agent::plan_cells(s);   // 6 cells, task-major
//   agent::write_file_atomic(dir + "/manifest.tsv", agent::manifest_text(cells));
//   cells = agent::read_manifest(dir);   // every field checked; SweepError (one line)
//
// Layout of a sweep directory (docs/sweeps.md): manifest.tsv, sweep.sbatch, one run
// directory per cell (TASK-AGENT-SEED, as `loadkit train --out` writes it), logs/ (each
// cell's output, exit status and lock; Slurm's job output) and report/ (loadkit report).
// Run directories and commands are relative to the sweep directory, so a sweep can be
// moved or copied to a cluster as a whole.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace agent {

// Bad sweep input (a manifest, a list, a cell directory): a one-line message.
class SweepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Cells per sweep: the paper's matrix is 8 tasks x 9 agents x 5 seeds = 360; ten times that
// leaves room for more seeds, and keeps a mistyped seed range (1-1000000) a one-line error.
inline constexpr std::size_t kMaxSweepCells = 4096;

struct SweepSpec {
  std::vector<std::string> tasks, agents;  // slugs (validated by the caller)
  std::vector<std::uint64_t> seeds;
  std::vector<std::string> train_args;  // flags every cell's train command carries
};

struct SweepCell {
  int index = 0;
  std::string task, agent;
  std::uint64_t seed = 0;
  std::string run_dir;                  // relative to the sweep directory
  std::vector<std::string> train_args;  // after `loadkit train`, --out included
  // filled by the reader of the train command (cli), not stored in the manifest:
  std::string expected_config;  // config.txt a run of this command writes
  std::uint64_t steps = 0;      // its step budget
};

// "1-5", "1,3,7", "2-3,9": ascending, distinct, each in [0, 2^63); SweepError otherwise.
std::vector<std::uint64_t> parse_seed_list(const std::string& text);
// "a,b,c" -> {"a","b","c"}; empty items and repeats are a SweepError naming `what`.
std::vector<std::string> parse_name_list(const std::string& text, const std::string& what);

// One cell per (task, agent, seed) in that nesting order; run_dir TASK-AGENT-SEED; the train
// command is --task T --agent A --seed S, then spec.train_args, then --out RUN_DIR.
// SweepError when a train argument is unsafe (below) or the matrix exceeds kMaxSweepCells.
std::vector<SweepCell> plan_cells(const SweepSpec& spec);

// Characters a manifest token may hold: letters, digits and . _ + - = , : / (no spaces,
// tabs, quotes or shell metacharacters, so the command column is a copy-pasteable command).
bool is_safe_token(const std::string& token);

std::string manifest_text(const std::vector<SweepCell>& cells);
// Parses and checks every field of every line (header, index order, known task and agent,
// decimal seed, a plain unique run directory named TASK-AGENT-SEED, a command that starts
// with `loadkit train` and names the same task, agent, seed and --out, safe tokens). `path`
// names the file in messages ("sweeps/x/manifest.tsv line 3: ...").
std::vector<SweepCell> parse_manifest(const std::string& text, const std::string& path);
// Reads DIR/manifest.tsv with parse_manifest; SweepError when it is missing or invalid.
std::vector<SweepCell> read_manifest(const std::string& sweep_dir);

// The command line of a cell as the manifest shows it: "loadkit train --task ...".
std::string cell_command(const SweepCell& c);

// sweep.sbatch: one array task per cell; the batch shell execs `loadkit sweep cell . ID`
// with `loadkit` the binary at `loadkit_path` (or $LOADKIT). `name` is the job name.
// Time limit, partition and the array are given by `loadkit sweep slurm` at submission.
std::string sbatch_text(const std::string& name, const std::string& loadkit_path);

}  // namespace agent
