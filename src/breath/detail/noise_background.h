#pragma once
// Internal to breath: the noise background of a periodogram, the sensor's
// noise (white, or of a measured shape) plus a power law, fitted by
// Whittle's likelihood with the peaks trimmed out.
#include <functional>
#include <vector>

namespace breathcam::detail {

/// S(f) = white · shape(f) + c · (f / f_ref)^−alpha, in the periodogram's
/// power units; shape 1 (white) unless given.
struct NoiseBackground {
  double white = 0, c = 0, alpha = 0, f_ref = 1;
  std::function<double(double)> shape;  ///< the sensor noise's spectral shape; empty: 1
  int bins_used = 0;                    ///< bins left in the fit after the trimming
  double operator()(double f) const;
};

struct NoiseBackgroundOptions {
  double max_alpha = 4;  ///< steepest power law tried (posture drift is 1/f²…1/f⁴)
  /// A bin whose power exceeds this × the fitted background is a peak (noise
  /// alone: e^−trim = 3·10⁻⁴ of bins), left out with its neighbours within
  /// trim_halfwidth bins (the window's main lobe), and the fit repeated.
  double trim = 8;
  int trim_halfwidth = 16;
  int trim_rounds = 3;
};

/// power[k]: the periodogram at frequency k·df (k = 0…); fitted over bins
/// [k0, k1]. Under Gaussian noise of any smooth spectrum of this form,
/// power[k] / S(k·df) is exponential with mean 1 (Whittle). The fit is the
/// maximum of that likelihood over alpha (a 0.1 grid) and white, c ≥ 0
/// (iteratively reweighted least squares at each alpha). shape: the sensor
/// noise's spectral shape (frequency → relative density, the white part's
/// form: a correlated noise is not white); empty: white.
NoiseBackground fit_noise_background(const std::vector<double>& power, double df, int k0, int k1,
                                     const NoiseBackgroundOptions& options = {},
                                     std::function<double(double)> shape = {});

}  // namespace breathcam::detail
