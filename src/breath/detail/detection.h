#pragma once
// Internal to breath: breath detection on a smoothed copy of the curve, the
// smoothing set by the breathing rate and the noise.
#include <vector>

#include "breath/breath_analysis.h"
#include "breath/detail/uniform.h"
#include "breath/sample_noise.h"

namespace breathcam::detail {

/// A trough or a peak, at sample i of the uniform grid.
struct Extremum {
  int i;
  bool peak;
};

/// Centred moving average of 2h + 1 samples, applied twice (a zero-phase triangle).
std::vector<double> smooth(const std::vector<double>& x, int h);
/// x minus its centred moving mean over 2h + 1 samples (fewer at the ends):
/// a high-pass whose response is zero at 0 Hz and at multiples of 1 / window.
std::vector<double> minus_moving_mean(const std::vector<double>& x, int h);
/// The L2 norm of smooth()'s kernel for half-width h: the factor by which it
/// scales white noise's σ.
double kernel_norm(int h);

struct Detection {
  int h = 1;                      ///< half-width of the detection smoothing, samples
  bool band_pass = false;         ///< s also lost its moving mean over a breath period
  std::vector<double> s;          ///< the curve filtered for detection
  double sigma = 0;               ///< the noise σ of s
  std::vector<Extremum> extrema;  ///< alternating, from a trough; on s
};

/// Troughs and peaks of the breaths in u (noise: the per-sample noise, white
/// or correlated, which sets the filtered noise's σ; rate: the whole curve's
/// spectral rate, which sets the smoothing and the minimum breath separation
/// when known).
Detection detect_extrema(const Uniform& u, const SampleNoise& noise, const RateEstimate& rate,
                         const BreathOptions& o);

}  // namespace breathcam::detail
