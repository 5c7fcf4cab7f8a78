#pragma once
/// Breath analysis of a volume-time curve (paper §III.B, equations 4–10):
/// breaths found, each one's trough, peak and end timed between samples, and
/// the recording's respiratory rate, tidal volume and inspiratory time.
#include <optional>
#include <string>
#include <vector>

#include "io/types.h"

namespace breathcam {

struct BreathOptions {
  /// Detection only: the curve is smoothed over this window (zero phase), so
  /// noise does not make extra extrema. Volumes and times are measured on the
  /// unsmoothed curve.
  double smooth_s = 0.2;
  /// A breath must rise and fall by this many noise σ (of the smoothed curve)…
  double min_prominence_sigma = 2.0;
  /// …and by this share of the median breath's amplitude (spontaneous breaths vary).
  double min_prominence_fraction = 0.4;
  /// Each extremum is refined by a local fit over ±this share of the median
  /// breath period (at least 3 samples a side).
  double fit_half_window_cycles = 0.12;
  /// RR and its SD are not reported when the breath periods' coefficient of
  /// variation exceeds this (breathing too irregular for one rate).
  double max_period_cv = 0.6;
  /// Amplitude below this many noise σ (of the unsmoothed curve): signal too weak.
  double min_snr = 3.0;
  /// A "breath" over this × the median breath's Vt is a motion artefact (the
  /// patient moved): not counted, with a warning. Sighs stay under it.
  double max_vt_factor = 3.0;
};

/// One breath: trough → peak → trough, volumes in mL, times in s.
struct BreathEvent {
  double t_start_s = 0, t_peak_s = 0, t_end_s = 0;
  double insp_ml = 0, exp_ml = 0;
  double vt_ml = 0;  ///< (insp + exp) / 2
  double it_s = 0;   ///< t_peak − t_start
};

/// The recording's figures; std::nullopt where they cannot be measured
/// (`warnings` says why).
struct BreathSummary {
  std::vector<BreathEvent> breaths;
  std::optional<double> rr_bpm,
      rr_sd_bpm;  ///< eq. 4, 6; SD: eq. 5 through eq. 6 (see docs/breath.md)
  std::optional<double> vt_ml, vt_sd_ml;  ///< eq. 7, 8
  std::optional<double> it_s, it_sd_s;    ///< eq. 9, 10
  double noise_ml = 0;                    ///< σ of the sample-to-sample noise
  std::vector<std::string> warnings;
};

/// The median of peak-to-peak intervals (s), pauses left out: intervals over
/// 2.5 × the lower quartile are not periods (with few breaths, a pause would
/// be the median). 0 when there are none.
double typical_breath_period(std::vector<double> intervals);

/// curve: samples in time order (t_s increasing); any rate, gaps allowed.
BreathSummary analyse_breaths(const std::vector<VolumeSample>& curve,
                              const BreathOptions& options = {});

}  // namespace breathcam
