// The paper's Table 3, transcribed from its main/experiments/success.tex (see paper_results.h).
#include "agent/paper_results.h"

#include "kitchen/model.h"

namespace agent {

namespace {

// The paper's columns are its eight tasks in kitchen::TaskId's order (kitchen/model.h).
static_assert(kitchen::kNumTasks == 8, "Table 3 has one column per task");

struct Row {
  const char* agent;
  double mean[kitchen::kNumTasks], se[kitchen::kNumTasks];
};

constexpr Row kTable3[] = {
    {"aodqn",
     {80.6, 89.6, 23.5, 80.6, 96.3, 48.5, 20.2, 81.4},
     {7.8, 3.0, 14.7, 12.9, 0.7, 18.2, 16.1, 7.3}},
    {"ocn",
     {77.6, 72.0, 43.4, 70.9, 38.2, 3.0, 23.2, 90.2},
     {13.9, 15.1, 16.3, 9.6, 20.9, 1.9, 18.0, 1.8}},
    {"cobra",
     {95.3, 93.4, 71.7, 88.6, 35.0, 15.1, 74.1, 92.7},
     {1.2, 1.4, 16.2, 3.3, 19.3, 13.5, 14.8, 1.4}},
    {"load",
     {94.4, 94.2, 81.9, 91.7, 94.5, 91.1, 88.1, 92.8},
     {1.8, 0.5, 4.4, 2.3, 1.0, 2.1, 3.4, 0.5}},
    {"oracle",
     {98.6, 98.8, 80.2, 97.7, 95.2, 93.3, 90.5, 96.6},
     {0.2, 0.2, 10.8, 0.2, 0.4, 2.3, 3.2, 0.2}},
};

}  // namespace

bool paper_max_success(const std::string& task, const std::string& agent, double* mean,
                       double* se) {
  kitchen::TaskId t;
  if (!kitchen::parse_task(task, &t)) return false;
  for (const Row& r : kTable3)
    if (agent == r.agent) {
      *mean = r.mean[static_cast<int>(t)];
      *se = r.se[static_cast<int>(t)];
      return true;
    }
  return false;
}

}  // namespace agent
