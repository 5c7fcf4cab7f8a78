#pragma once
/// The per-sample noise of a volume curve.
#include <vector>

#include "io/types.h"

namespace breathcam {

/// σ of the sample-to-sample noise, robustly: each recorded sample against
/// the line through its two neighbours, e = v_i − (a v_{i−1} + b v_{i+1})
/// with the timestamps' weights, then MAD(e / √(1 + a² + b²)) / 0.6745.
/// Breaths barely enter it (a breath is nearly straight over three samples).
/// curve: ≥ 3 samples, t increasing; 0 for fewer.
double sample_noise_sigma(const std::vector<VolumeSample>& curve);

/// A line of the curve's spectrum that is not noise (a breath's power near
/// its rate or a harmonic): it enters the noise's residuals where the curve
/// samples it coarsely.
struct SpectralLine {
  double f_hz = 0;
  double variance = 0;  ///< its share of the curve's variance, the curve's unit squared
};

/// The noise as a first-order autoregression (AR(1)) of lag-1 correlation
/// rho between successive samples: the shape of a depth camera's error
/// through its own exponential temporal filter, or of a fixed speckle
/// pattern over a still chest. White (rho 0) unless the residuals prove
/// otherwise.
struct SampleNoise {
  double sigma = 0;  ///< sample_noise_sigma: the noise seen between neighbours
  double rho = 0;    ///< lag-1 correlation of the noise, ≥ 0 (a lower bound; below)
  /// The noise's power spectral density at ω (radians per sample) ÷ that of
  /// white noise of σ: 1 everywhere when rho = 0. Above 1 at low
  /// frequencies: the noise that sigma does not see.
  double relative_density(double omega) const;
};

struct SampleNoiseOptions {
  /// rho is read at the lower confidence bound of the residual variances'
  /// ratio, this many standard errors below it, so that white noise is
  /// taken for correlated rarely and little (13 % of white curves, ρ ≤ 0.01
  /// in 90 %), and correlated noise is understated rather than overstated.
  double confidence_z = 1;
  /// The correlation is not measured when the breath's lines would make
  /// more than this share of the lag-3 residuals' variance (a fast breath
  /// sampled coarsely); below it, that share is taken out…
  double max_leakage = 0.25;
  /// …and where the breath's period spans fewer samples than this, more than
  /// coarse_max_leakage: there its higher harmonics, which the lines leave
  /// out, enter the residuals as much as its fundamental (a spontaneous
  /// infant's 40 /min at 15 fps: the lines explained 70 % of what a
  /// noise-free breath left at lag 3).
  double coarse_samples_per_period = 30;
  double coarse_max_leakage = 0.02;
};

/// σ as sample_noise_sigma, and rho from the residuals at lag 1 and lag 3
/// (each sample against the line through its neighbours 1 and 3 samples
/// away): under AR(1) noise of marginal variance s² their variances are
/// s² g(L), g(L) = 1.5 − 2ρᴸ + ρ²ᴸ/2, so their ratio g(3)/g(1) is 1 for
/// white noise and grows with ρ (2.5 at ρ 0.7). Each variance is the mean
/// square of residuals winsorised at 3.5 robust σ (a breath's corner is a
/// sparse spike there); the ratio's relative standard error is 2.3/√n
/// (measured on Gaussian AR(1) noise, ρ 0–0.9, 975 samples). lines: the
/// breath's spectrum, its fundamental first (none: empty); a line of variance V at ω per sample
/// adds V (1 − cos Lω)² / 1.5 to the lag-L residuals' variance, which is
/// taken out. rho is at most 0.9: beyond it the two lags cannot tell ρ apart.
SampleNoise sample_noise(const std::vector<VolumeSample>& curve,
                         const std::vector<SpectralLine>& lines = {},
                         const SampleNoiseOptions& options = {});

}  // namespace breathcam
