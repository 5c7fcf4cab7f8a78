#pragma once
/// The volume-time curve as a picture (like the paper's Fig. 7–8): every
/// breath's trough and peak marked, the results written on it. SVG.
#include <string>
#include <vector>

#include "breath/breath_analysis.h"
#include "io/types.h"

namespace breathcam {

/// SVG text, 1000 × 420 px: curve (volume relative to its lowest sample),
/// troughs (blue) and peaks (red) of the breaths, RR / Vt / IT in the title.
std::string volume_plot_svg(const std::vector<VolumeSample>& curve, const BreathSummary& breaths,
                            const std::string& title);
void write_volume_plot_svg(const std::string& path, const std::vector<VolumeSample>& curve,
                           const BreathSummary& breaths, const std::string& title);

}  // namespace breathcam
