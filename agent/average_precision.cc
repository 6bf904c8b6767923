// Average precision as sklearn.metrics.average_precision_score (see average_precision.h).
#include "agent/average_precision.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace agent {

double average_precision(const float* scores, const std::uint8_t* labels, int n, int stride,
                         int col) {
  if (n <= 0) return 0.0;
  // descending score; the index breaks ties only to make the order total (ties form one
  // operating point below, so their order never changes the result)
  std::vector<int> order(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) order[i] = i;
  const auto score = [&](int i) { return scores[static_cast<std::size_t>(i) * stride + col]; };
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const float sa = score(a), sb = score(b);
    if (sa != sb) return sa > sb;
    return a < b;
  });
  long positives = 0;
  for (int i = 0; i < n; ++i) positives += labels[static_cast<std::size_t>(i) * stride + col] != 0;
  if (positives == 0) return 0.0;  // sklearn: recall := 1 everywhere, so no recall steps
  const double total = static_cast<double>(positives);
  double ap = 0, prev_recall = 0;
  long tp = 0;
  for (int k = 0; k < n; ++k) {
    const int i = order[k];
    tp += labels[static_cast<std::size_t>(i) * stride + col] != 0;
    // an operating point at the last sample of each run of equal scores
    if (k + 1 < n && score(order[k + 1]) == score(i)) continue;
    const double recall = static_cast<double>(tp) / total;
    const double precision = static_cast<double>(tp) / static_cast<double>(k + 1);
    ap += (recall - prev_recall) * precision;
    prev_recall = recall;
  }
  return ap;
}

MeanAp mean_and_se(const double* values, int k) {
  MeanAp r;
  r.columns = k;
  if (k <= 0) return r;
  double sum = 0;
  for (int i = 0; i < k; ++i) sum += values[i];
  r.map = sum / k;
  if (k < 2) return r;
  double ss = 0;
  for (int i = 0; i < k; ++i) ss += (values[i] - r.map) * (values[i] - r.map);
  r.se = std::sqrt(ss / (k - 1)) / std::sqrt(static_cast<double>(k));
  return r;
}

MeanAp mean_average_precision(const float* scores, const std::uint8_t* labels, int n, int C,
                              EmptyColumns empty, double* per_class) {
  std::vector<double> used;
  for (int c = 0; c < C; ++c) {
    bool any = false;
    for (int i = 0; i < n && !any; ++i) any = labels[static_cast<std::size_t>(i) * C + c] != 0;
    if (!any && empty == EmptyColumns::kSkip) {
      if (per_class != nullptr) per_class[c] = -1.0;
      continue;
    }
    const double ap = average_precision(scores, labels, n, C, c);
    if (per_class != nullptr) per_class[c] = ap;
    used.push_back(ap);
  }
  return mean_and_se(used.data(), static_cast<int>(used.size()));
}

}  // namespace agent
