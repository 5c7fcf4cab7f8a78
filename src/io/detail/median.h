#pragma once
// Internal: the median the stages share (breath analysis, the volume stage's
// camera clock, the network source, inspect).
#include <algorithm>
#include <vector>

namespace breathcam::detail {

/// Upper median (the element at n/2 once sorted); 0 for none.
inline double median(std::vector<double> x) {
  if (x.empty()) return 0;
  const size_t m = x.size() / 2;
  std::nth_element(x.begin(), x.begin() + m, x.end());
  return x[m];
}

}  // namespace breathcam::detail
