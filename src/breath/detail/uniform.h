#pragma once
// Internal to breath: a volume curve on a uniform time grid.
#include <algorithm>
#include <cmath>
#include <vector>

#include "io/detail/median.h"
#include "io/types.h"

namespace breathcam::detail {

/// Samples v[i] at t0 + i·dt.
struct Uniform {
  double t0 = 0, dt = 0;
  std::vector<double> v;
  double t(double i) const { return t0 + i * dt; }
};

/// The curve (≥ 2 samples, t increasing) linearly interpolated onto a grid at
/// its median sample interval; gaps are bridged.
inline Uniform resample(const std::vector<VolumeSample>& c) {
  std::vector<double> d;
  for (size_t k = 1; k < c.size(); ++k) d.push_back(c[k].t_s - c[k - 1].t_s);
  Uniform u;
  u.t0 = c.front().t_s;
  u.dt = median(d);
  const size_t n = static_cast<size_t>(std::floor((c.back().t_s - u.t0) / u.dt + 1e-9)) + 1;
  u.v.resize(n);
  size_t k = 0;
  for (size_t i = 0; i < n; ++i) {
    const double t = u.t(static_cast<double>(i));
    while (k + 2 < c.size() && c[k + 1].t_s < t) ++k;
    const double f = std::clamp((t - c[k].t_s) / (c[k + 1].t_s - c[k].t_s), 0.0, 1.0);
    u.v[i] = c[k].volume_ml + f * (c[k + 1].volume_ml - c[k].volume_ml);
  }
  return u;
}

}  // namespace breathcam::detail
