#include "varen/learning/paired_statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "varen/model/error.h"

namespace varen::learning {

SampleSummary summarize_sample(const std::vector<double>& values) {
  SampleSummary summary;
  summary.count = static_cast<int>(values.size());
  if (values.empty()) return summary;
  summary.mean = std::accumulate(values.begin(), values.end(), 0.0) / values.size();
  if (values.size() < 2) return summary;
  double squares = 0.0;
  for (double value : values) squares += (value - summary.mean) * (value - summary.mean);
  summary.std = std::sqrt(squares / (values.size() - 1));
  return summary;
}

WilcoxonTest wilcoxon_signed_rank(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size())
    throw Error("Wilcoxon signed-rank test: " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
                " values, expected pairs");
  std::vector<double> differences;
  for (size_t i = 0; i < a.size(); ++i) {
    const double d = a[i] - b[i];
    if (std::isnan(d)) throw Error("Wilcoxon signed-rank test: a value is NaN");
    if (d != 0.0) differences.push_back(d);
  }
  WilcoxonTest test;
  const int n = static_cast<int>(differences.size());
  test.pairs = n;
  if (n == 0) return test;
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int i, int j) { return std::abs(differences[i]) < std::abs(differences[j]); });
  double tie_correction = 0.0;
  for (int start = 0; start < n;) {
    int end = start + 1;
    while (end < n && std::abs(differences[order[end]]) == std::abs(differences[order[start]])) ++end;
    const double rank = 0.5 * (start + 1 + end);  // Average of ranks start+1 .. end.
    for (int k = start; k < end; ++k)
      if (differences[order[k]] > 0.0) test.w_plus += rank;
    const double t = end - start;
    tie_correction += (t * t * t - t) / 48.0;
    start = end;
  }
  const double mean = n * (n + 1) / 4.0;
  const double variance = n * (n + 1) * (2.0 * n + 1) / 24.0 - tie_correction;
  if (variance <= 0.0) return test;
  test.z = (test.w_plus - mean) / std::sqrt(variance);
  test.p_value = std::erfc(std::abs(test.z) / std::sqrt(2.0));
  return test;
}

}  // namespace varen::learning
