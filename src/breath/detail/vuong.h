#pragma once
// Vuong's test (1989) for two non-nested models fitted to the same samples.
#include <algorithm>
#include <cmath>
#include <vector>

namespace breathcam::detail {

// Vuong's statistic for two non-nested models fitted to the same samples
// (residuals a and b, in units of σ): the log-likelihood ratio of b over a,
// divided by its own standard error from the samples' scatter of the
// per-sample ratios. Large and positive: b fits better, consistently, not
// by a few samples (a movement, an artefact) it happens to absorb.
// penalty: what b's extra parameters are worth (Vuong's corrected statistic:
// e.g. ½ ln n for each, Schwarz's), taken off the ratio.
inline double vuong_z(const std::vector<double>& a, const std::vector<double>& b,
                      double penalty = 0) {
  const size_t n = std::min(a.size(), b.size());
  if (n < 2) return 0;
  double sum = 0, sum2 = 0;
  for (size_t i = 0; i < n; ++i) {
    const double d = 0.5 * (a[i] * a[i] - b[i] * b[i]);
    sum += d, sum2 += d * d;
  }
  const double mean = sum / n, var = std::max(0.0, sum2 / n - mean * mean);
  const double ratio = sum - penalty;
  if (var > 0) return ratio / std::sqrt(n * var);
  // Every sample equally far in favour of one model: beyond any doubt.
  return ratio > 0 ? HUGE_VAL : ratio < 0 ? -HUGE_VAL : 0;
}

}  // namespace breathcam::detail
