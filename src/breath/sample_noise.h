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

}  // namespace breathcam
