// Average precision exactly as scikit-learn's average_precision_score (sklearn 1.2).
//
//   double ap = agent::average_precision(scores, labels, n);            // one binary column
//   double per_class[C];
//   agent::MeanAp m = agent::mean_average_precision(scores, labels, n, C,
//                                                   agent::EmptyColumns::kSkip, per_class);
//   m.map;  m.se;  m.columns;                  // macro mean, s.e. over columns, columns used
//
// Step-wise, not interpolated: AP = sum_k (R_k - R_{k-1}) P_k over the distinct score values
// in descending order (R_0 = 0), where P_k and R_k count every sample scoring >= the k-th
// value, so tied scores enter as one operating point (sklearn's _binary_clf_curve). A
// column without positives has AP 0 (sklearn sets its recall to 1 everywhere and warns);
// EmptyColumns::kKeep averages those zeros in as sklearn's macro average does, kSkip leaves
// them out (the probe's choice, docs/probe.md). Scores/labels are row-major [n, C].
// Cross-checked against sklearn in tests/agent/average_precision_test.cc. Not a hot path
// (it sorts into a std::vector).
#pragma once

#include <cstdint>

namespace agent {

// AP of column `col` of scores/labels [n, stride]; labels are 0/1. n == 0 gives 0.
double average_precision(const float* scores, const std::uint8_t* labels, int n, int stride = 1,
                         int col = 0);

enum class EmptyColumns { kKeep, kSkip };

struct MeanAp {
  double map = 0;   // mean of the per-column APs used
  double se = 0;    // standard error of that mean: sample s.d. / sqrt(columns); 0 for 1 column
  int columns = 0;  // columns averaged
};

// Macro mean over the C columns (sklearn average="macro"). per_class (may be null) gets
// every column's AP, -1 for a skipped empty column.
MeanAp mean_average_precision(const float* scores, const std::uint8_t* labels, int n, int C,
                              EmptyColumns empty, double* per_class = nullptr);

// Mean and standard error (sample s.d. / sqrt(k), 0 when k < 2) of k values.
MeanAp mean_and_se(const double* values, int k);

}  // namespace agent
