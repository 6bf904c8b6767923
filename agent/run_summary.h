// summary.txt, the one line a run writes when it has trained its whole budget (its absence
// means the run has not finished), and its reader.
//
//   agent::RunSummary s;  s.task = "fill-cup";  ...;  write_file_atomic(path, summary_text(s));
//   agent::RunSummary r = agent::read_summary("runs/fill-cup-load-1/summary.txt");
//
// The line: "done: task T agent A preset P seed N steps N episodes N max eval success F
// final F updates N train time S s weights HEX". read_summary refuses anything else in one
// line naming the file (FormatError), so a report never tabulates a damaged summary.
#pragma once

#include <cstdint>
#include <string>

namespace agent {

struct RunSummary {
  std::string task, agent, preset;
  std::uint64_t seed = 0, steps = 0, episodes = 0, updates = 0;
  double max_eval_success = 0, final_eval_success = 0;  // written with 3 decimals
  double train_seconds = 0;                             // wall time of training, whole seconds
  std::uint64_t weights = 0;                            // agent::weights_hash
};

std::string summary_text(const RunSummary& s);
RunSummary parse_summary(const std::string& path, const std::string& text);
RunSummary read_summary(const std::string& path);

}  // namespace agent
