#pragma once
/// Whether a curve settles its inspiratory flow profile: the kept whole-breath
/// fits against the same runs fitted with the other kind of flow
/// (BreathFitOptions::compare_flow_shapes; docs/breath.md, "The inspiratory
/// shape in noise").
#include <optional>
#include <string>
#include <vector>

#include "breath/breath_fit.h"

namespace breathcam::detail {

/// A warning when the other kind of flow is not clearly the worse fit (it
/// holds at least `min_weight` of the evidence, its Akaike weight averaged
/// over the breaths; it may hold more: the kept kind is chosen by the rule in
/// breath_fit.cpp, which the bench found the better one on ventilated curves)
/// and its mean Vt lies more than two standard errors of the kept breaths'
/// mean Vt from theirs: then Vt and IT depend on a choice the samples did not
/// make. Over the fits that are ok and have the other fit; none with fewer
/// than 3.
std::optional<std::string> unsettled_flow_warning(const std::vector<FittedBreath>& fits,
                                                  double min_weight = 0.1);

}  // namespace breathcam::detail
