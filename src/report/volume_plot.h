#pragma once
/// The volume-time curve as a picture (like the paper's Fig. 7–8): every
/// breath's trough and peak marked, the results written on it; beside it the
/// breaths' tidal flow–volume loops (issue 17). SVG.
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "breath/breath_analysis.h"
#include "breath/regional_breaths.h"
#include "breath/tidal_flow.h"
#include "io/types.h"

namespace breathcam {

/// The regional curves to draw beside the whole (issue 17; docs/regions.md).
struct PlotRegions {
  const RegionalCurves* curves = nullptr;    ///< one value a curve sample
  const RegionalSummary* summary = nullptr;  ///< for the legend's figures
};

/// The flow–volume panel's content in data units: what volume_plot_svg
/// draws, computed from the curve and its breaths alone with the default
/// TidalFlowOptions (as the callers' report.json figures are), so that every
/// caller of the plot gets the loops.
struct FlowVolumeLoops {
  /// Per breath (same order as the breaths): flow_volume_loop's points
  /// (volume above the breath's start, mL; flow, mL/s, positive =
  /// inspiration, tidal_flow_ml_s's sign, not the plot's). Empty where the
  /// breath has fewer than 3 points with a flow.
  std::vector<std::vector<std::pair<double, double>>> loops;
  std::vector<BreathFlow> flows;  ///< tidal_flow_parameters, per breath
  TidalFlowSummary indices;       ///< the means of tPTEF/tE and VPTEF/VE over `flows`
  /// The breath drawn emphasised: of those with a loop, the one whose Vt
  /// (BreathEvent::vt_ml) is nearest the median of their Vts (the first on a tie).
  std::optional<std::size_t> typical;
  /// The extent of all loops (0 without any): volume (mL) and flow (mL/s,
  /// positive = inspiration; the largest expiratory flow is −flow_min_ml_s).
  double volume_min_ml = 0, volume_max_ml = 0, flow_min_ml_s = 0, flow_max_ml_s = 0;
  /// Why there is no loop ("no breaths", "no flow: …"); empty when there is one.
  std::string note;
};

/// The loops of `breaths` on `curve`: the flow is tidal_flow_ml_s at the
/// breaths' typical period (typical_breath_period of their durations, as
/// tidal_flow_parameters takes it). Does not throw on a curve the flow
/// refuses (times not increasing, values not finite): that gives no loops,
/// with `note` saying why, so that the plot is still drawn.
FlowVolumeLoops flow_volume_loops(const std::vector<VolumeSample>& curve,
                                  const std::vector<BreathEvent>& breaths);

/// SVG text, 1440 × 420 px. Left (1000 px): curve (volume relative to its
/// lowest sample), troughs (blue) and peaks (red) of the breaths, RR / Vt /
/// IT in the title. With regions: the thorax (green) and abdomen (orange)
/// curves, each about its own mean drawn at the whole curve's mean, so that
/// their phase and share show; their shares and phase angle in a second line.
/// Right (440 px): the tidal flow–volume loops (flow_volume_loops): x =
/// volume above the breath's start (mL), y = flow (mL/s) with expiration
/// upward (positive) and inspiration downward, the infant lung function
/// convention (Bates et al. 2000); every breath faint grey, the typical one
/// (Vt nearest the median) bold purple, its PTEF marked (at the loop's
/// sample of largest expiratory flow) and its span shaded on the time curve;
/// the tPTEF/tE and VPTEF/VE means above. Without breaths or flow the panel
/// is kept (the picture's size does not change) and says why there is no loop.
std::string volume_plot_svg(const std::vector<VolumeSample>& curve, const BreathSummary& breaths,
                            const std::string& title, const PlotRegions& regions = {});
void write_volume_plot_svg(const std::string& path, const std::vector<VolumeSample>& curve,
                           const BreathSummary& breaths, const std::string& title,
                           const PlotRegions& regions = {});

}  // namespace breathcam
