#pragma once
/// Breath analysis of a volume-time curve (paper §III.B, equations 4–10):
/// breaths found, each one's trough, peak and end timed between samples, and
/// the recording's respiratory rate, tidal volume and inspiratory time.
#include <optional>
#include <string>
#include <vector>

#include "breath/breath_fit.h"
#include "breath/rate_estimate.h"
#include "io/types.h"

namespace breathcam {

struct BreathOptions {
  /// The typical rate, from the whole curve's spectrum, before detection.
  RateOptions rate;
  /// Each breath's volumes and times from a fit of the whole breath
  /// (breath_fit.h) started at the local extremum fits below.
  BreathFitOptions fit;
  /// Detection only: the curve is smoothed (zero phase) so that noise does
  /// not make extra extrema; volumes and times are measured on the unsmoothed
  /// curve. The smoothing window is at least smooth_s…
  double smooth_s = 0.2;
  /// …and, where the rate is known, as long as it takes for the breath to
  /// stand detection_snr × the smoothed noise above it (the rate's amplitude
  /// against the measured noise), up to max_smooth_cycles of the period (a
  /// window of a quarter period keeps 81 % of the breath's fundamental).
  double detection_snr = 10;
  double max_smooth_cycles = 0.5;
  /// Where the rate is known, peaks closer than this share of its period are
  /// one breath (the smaller one is a noise bump on it).
  double min_separation_cycles = 0.4;
  /// Breaths whose median rise and fall on the detection curve exceed this
  /// many σ of its noise are clear on their own (a breath missed or split at
  /// that level is rare: a count unlike the rhythm's is then irregular
  /// breathing); weaker ones are trusted only when their count agrees with
  /// the spectral rate.
  double clear_breath_snr = 8;
  /// Where the breaths are too weak to trust, RR comes from the spectrum
  /// alone when its rhythm is robust and the breaths found at that rate
  /// number at least this share of what it expects over the curve.
  double spectrum_min_breath_share = 0.75;
  /// …or, however few breaths are found, when the rhythm is robust and this
  /// unlikely from noise (its false-alarm chance), with no sign of a
  /// fundamental below it (f/2, f/3: a false-alarm chance of at least
  /// spectrum_alone_subharmonic there). Below about one σ a sample the
  /// detection misses breaths that the whole curve's spectrum still shows
  /// beyond doubt; a harmonic taken for the rate would show its fundamental.
  double spectrum_alone_false_alarm = 1e-6;
  double spectrum_alone_subharmonic = 1e-2;
  /// …or when the rhythm stands out of the curve's own noise, whatever its
  /// colour (the fitted white + power-law background), this unlikely by chance.
  double spectrum_alone_coloured_false_alarm = 1e-3;
  /// A rhythm that could be the curve's own noise (of the fitted colour) with
  /// this chance or more gives no rate from the spectrum alone, and halves
  /// the quality of breaths that agree with it: posture drift and sway make
  /// wobbles at 4–8 /min that stand far above the white floor, and that a
  /// detection judged against the white noise takes for clear breaths
  /// (docs/breath.md, "Drift alone"). 1: off.
  double max_coloured_false_alarm = 0.3;
  /// Clear breaths whose count differs from a robust rhythm's by more than
  /// this share, with no pause among them, are not trusted either (split by
  /// drift or merged).
  double max_count_mismatch = 0.05;
  /// The detection SNR at which quality is 0.5 (with the rhythm confirmed).
  double quality_half_snr = 5;
  /// The breath count agrees with the spectral rate when it is within half a
  /// breath of what the rate expects between the first and last peak, or
  /// within this share of it (long recordings, whose rate varies).
  double rate_agreement = 0.02;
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
  /// Vt and the times are not reported when the mean breath is below this
  /// many σ of the per-sample noise: noise that size biases them, the local
  /// fits by +20…+60 %, the whole-breath fit by 9–13 % at 3 σ (the rate stays,
  /// from the breaths' timing).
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
  double te_s = 0;   ///< t_end − t_peak
  /// rms of the samples about the whole-breath fit; null where the breath
  /// comes from the local extremum fits (fit off or failed).
  std::optional<double> fit_rms_ml;
};

/// The recording's figures; std::nullopt where they cannot be measured
/// (`warnings` says why).
struct BreathSummary {
  std::vector<BreathEvent> breaths;
  /// Peak times of "breaths" left out as motion artefacts (s). The intervals
  /// across them are no breath periods: eq. 4 leaves them out.
  std::vector<double> artefacts_s;
  std::optional<double> rr_bpm,
      rr_sd_bpm;  ///< eq. 4, 6 over intervals between adjacent breaths; SD: eq. 5 through eq. 6
  std::optional<double> vt_ml, vt_sd_ml;      ///< eq. 7, 8
  std::optional<double> it_s, it_sd_s;        ///< eq. 9, 10
  std::optional<double> te_s, te_sd_s;        ///< expiratory time, as eq. 9, 10
  std::optional<double> ie_ratio;             ///< mean IT ÷ mean Te
  std::optional<double> minute_volume_l_min;  ///< Vt × RR ÷ 1000
  /// How RR was found: "breaths" (eq. 4 on the breaths), "spectrum" (the
  /// curve's spectral peak, when the breaths cannot be told from noise), or
  /// empty when there is no rate.
  std::string rr_source;
  /// 0–1, how clearly the curve shows breathing (docs/breath.md): the
  /// breaths' detection SNR d as d² / (d² + quality_half_snr²), halved when
  /// the breath count and the spectral rate disagree or either is missing
  /// (not for a curve too short for a spectral rate).
  double quality = 0;
  double noise_ml = 0;  ///< σ of the sample-to-sample noise
  /// The breaths' median rise/fall on the smoothed curve ÷ its noise σ.
  double detection_snr = 0;
  RateEstimate spectral;  ///< the whole curve's spectral rate
  /// The breaths fitted with the other kind of inspiratory flow give a Vt
  /// that differs from the kept fit's by over 2 standard errors, and that fit
  /// holds a share of the evidence: Vt and IT depend on a flow shape the
  /// curve does not settle (a warning says by how much).
  bool flow_unsettled = false;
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
