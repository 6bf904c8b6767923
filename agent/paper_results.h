// The paper's reported results, so a report can set ours beside them: Table 3 (appendix
// "Success rate of competing auxiliary tasks"), the maximum success rate during training,
// mean +- standard error over its seeds, per task and method.
//
//   double mean, se;
//   if (agent::paper_max_success("fill-cup", "load", &mean, &se)) ...   // 94.5, 1.0
//
// Methods by our agent slugs: "aodqn" (no auxiliary task), "ocn", "cobra", "load" (the
// Attentive Object-Model), "oracle" (ground-truth object information); the other agents
// are the paper's ablations, reported only as figures.
#pragma once

#include <string>

namespace agent {

// Percent; false when the paper's Table 3 has no cell for (task, agent).
bool paper_max_success(const std::string& task, const std::string& agent, double* mean, double* se);

}  // namespace agent
