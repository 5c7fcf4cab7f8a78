#pragma once
// Internal to breath: a recording's figures from its breaths.
#include <vector>

#include "breath/breath_analysis.h"

namespace breathcam::detail {

/// Fills r's figures (eq. 4–10, spec §5.1), the rate's source and the
/// quality from r.breaths, r.spectral and r.noise_ml. swing: each breath's
/// lesser rise or fall on the detection curve, whose noise σ is sigma.
/// [t_first, t_last]: the curve's time span, s. Breaths too weak to trust
/// are cleared, with a warning.
void summarise(BreathSummary& r, const std::vector<double>& swing, double sigma, double t_first,
               double t_last, const BreathOptions& o);

}  // namespace breathcam::detail
