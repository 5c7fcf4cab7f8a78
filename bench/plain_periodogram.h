#pragma once
// The benches' reference rate: the top peak of a plain periodogram.
#include <unsupported/Eigen/FFT>

#include <cmath>
#include <complex>
#include <vector>

#include "io/types.h"

namespace breathcam::bench {

/// The top peak of the mean-removed curve's periodogram in 4–150 /min (zero-padded
/// 8×, no window), /min. c: ≥ 2 samples, evenly spaced.
inline double plain_periodogram_bpm(const std::vector<VolumeSample>& c) {
  const int n = static_cast<int>(c.size());
  const double dt = (c.back().t_s - c.front().t_s) / (n - 1);
  double m = 0;
  for (const VolumeSample& s : c) m += s.volume_ml / n;
  int nfft = 1;
  while (nfft < 8 * n) nfft *= 2;
  std::vector<double> in(nfft, 0.0);
  for (int i = 0; i < n; ++i) in[i] = c[i].volume_ml - m;
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> X;
  fft.fwd(X, in);
  const double df = 1 / (nfft * dt);
  int best = -1;
  for (int k = static_cast<int>(std::ceil(4 / 60.0 / df)); k <= 2.5 / df && k < nfft / 2; ++k)
    if (best < 0 || std::norm(X[k]) > std::norm(X[best])) best = k;
  return 60 * best * df;
}

}  // namespace breathcam::bench
