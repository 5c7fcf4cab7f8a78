#pragma once
/// Where each breath goes (issue 17): the thorax's and abdomen's, the
/// patient's left and right side's share of it, and the thoraco-abdominal
/// asynchrony, from regional curves that add up to the whole curve.
#include <optional>
#include <string>
#include <vector>

#include "breath/breath_analysis.h"
#include "breath/thoraco_abdominal.h"
#include "io/types.h"

namespace breathcam {

/// One value a sample of the whole curve, mL; thorax + abdomen = left +
/// right = the whole (an offset aside). left and right may both be empty (a
/// belt pair gives thorax and abdomen only).
struct RegionalCurves {
  std::vector<double> thorax_ml, abdomen_ml, left_ml, right_ml;
};

struct RegionalOptions {
  PhaseAngleOptions phase;
  /// A region's level at an instant: a quadratic fitted to its samples
  /// within ± this share of the breath's period (and at least ± 1.5
  /// samples). The same linear operator on every region, so the regions'
  /// changes add up to the whole's exactly; a quadratic, not a line, because
  /// a peak is curved, and differently in regions out of phase.
  double level_window_cycles = 0.05;
};

/// One breath's regional figures. Each region's volume change is the whole
/// breath's definition (spec §5: the mean of inspired and expired) taken at
/// the whole breath's onset, peak and end (as optoelectronic plethysmography
/// takes compartments' changes between the chest wall's end-expiration and
/// end-inspiration): a region moving against the breath has a negative one.
struct RegionalBreath {
  double thorax_ml = 0, abdomen_ml = 0;
  std::optional<double> left_ml, right_ml;  ///< absent without left and right curves
  std::optional<double> taa_deg;            ///< phase angle, cross-correlation (reported)
  std::optional<double> lissajous_deg;      ///< phase angle, Konno–Mead loop
  std::optional<PhaseRelation> relation;
  /// Each region's timing against the whole breath: the phase by which its
  /// motion lags the whole curve's, by the cross-correlation of the two
  /// breaths' fitted harmonics (thoraco_abdominal_phase with the whole in the
  /// thorax's place), signed in (−180°, 180°]: negative where the region
  /// leads, about ±180° where it moves against the breath; 360·Δt/T for a
  /// region delayed by Δt. Null where either barely moves or the breath has
  /// too few samples; left and right absent without side curves.
  std::optional<double> thorax_lag_deg, abdomen_lag_deg, left_lag_deg, right_lag_deg;
};

struct RegionalSummary {
  std::vector<RegionalBreath> breaths;  ///< one per BreathSummary breath
  /// Means and SDs over the breaths, % of Vt (thorax share = thorax ÷
  /// (thorax + abdomen); the abdomen's is 100 − it; likewise left).
  std::optional<double> thorax_share_pct, thorax_share_sd_pct;
  std::optional<double> left_share_pct, left_share_sd_pct;
  /// Over the breaths with an angle: the mean of their signed angles on the
  /// circle, folded into 0–180° (BreathPhase::signed_deg), and the SD of the
  /// folded angles.
  std::optional<double> taa_deg, taa_sd_deg;
  int synchronous = 0, asynchronous = 0, paradoxical = 0;
  /// Each region's lag behind the whole (RegionalBreath::thorax_lag_deg …):
  /// the breaths' lags averaged on the circle, in (−180°, 180°].
  std::optional<double> thorax_lag_deg, abdomen_lag_deg, left_lag_deg, right_lag_deg;
  std::vector<std::string> warnings;
};

/// curve: the whole curve the breaths were found on; regions: its regional
/// curves (one value a sample); breaths: analyse_breaths(curve). Throws Error
/// when a regional curve's length is not the curve's (left and right may
/// both be empty).
RegionalSummary analyse_regions(const std::vector<VolumeSample>& curve,
                                const RegionalCurves& regions, const BreathSummary& breaths,
                                const RegionalOptions& options = {});

}  // namespace breathcam
