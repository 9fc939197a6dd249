#pragma once
// The statistics of the paper's comparison tables (section 4, Tables 1 and 2): the mean and
// standard deviation of a per-frame error, and the Wilcoxon signed-rank test between two models
// measured on the same frames.

#include <vector>

namespace varen::learning {

struct SampleSummary {
  int count = 0;
  double mean = 0.0;
  double std = 0.0;  // Sample standard deviation (denominator count - 1); 0 below two values.
};

SampleSummary summarize_sample(const std::vector<double>& values);

struct WilcoxonTest {
  int pairs = 0;         // Pairs with a nonzero difference (zeros are dropped, Wilcoxon's rule).
  double w_plus = 0.0;   // Sum of the ranks of |a - b| over the pairs with a > b (ties: average ranks).
  double z = 0.0;        // (w_plus - n(n+1)/4) / sigma, no continuity correction.
  double p_value = 1.0;  // Two-sided, normal approximation: erfc(|z| / sqrt 2); 1 without pairs.
};

// The signed-rank test of a_i - b_i, with sigma^2 = n(n+1)(2n+1)/24 - sum_ties (t^3 - t)/48 (the
// tie correction). The normal approximation is good from about ten pairs. Throws varen::Error when
// the two lists differ in length or hold a NaN.
WilcoxonTest wilcoxon_signed_rank(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace varen::learning
