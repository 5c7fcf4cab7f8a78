#pragma once
/// The typical breathing rate of a whole curve, from its spectrum: what the
/// breath detection needs to know before it looks for breaths (how much to
/// smooth, how far apart breaths can be), and a check on the breath count.
#include <optional>
#include <string>
#include <vector>

#include "breath/sample_noise.h"
#include "io/types.h"

namespace breathcam {

struct RateOptions {
  double min_bpm = 4;    ///< physiological band: slow adult breathing…
  double max_bpm = 150;  ///< …to a premature infant's
  /// A spectral peak this likely (or more) to arise from noise alone is no
  /// rate: it does not guide the breath detection…
  double max_false_alarm = 1e-2;
  /// …and one this likely is not reported on its own (`robust`), without
  /// breaths that confirm it.
  double max_false_alarm_alone = 1e-3;
  /// A rhythm also stands this many times above the median power around it
  /// (k/3…k/1.5 and 1.5k…3k): a peak, not a slope of the background.
  double min_peak_contrast = 2;
  /// A sub-harmonic f/k (k = 2, 3) of the dominant peak f is the rate instead
  /// when it holds at least this share of f's power (a breath whose shape
  /// puts more power in its second harmonic than in its fundamental: a
  /// double-humped breath, a flat-topped ventilator breath) and stands out of
  /// the fitted noise background by itself, or through its harmonics that f
  /// cannot explain (j·f/k, j not a multiple of k). Posture drift near f/2
  /// has neither.
  double subharmonic_power_share = 0.5;
  /// A transient beyond this many robust scales (1.4826 MAD) of the curve is
  /// a movement, not breathing: it is gated out of the spectrum when brief…
  double transient_mads = 4;
  /// …and covers at most this share of the curve (beyond 1.25 × transient_mads, a fifth).
  double transient_max_share = 0.05;
};

/// A span of the curve gated out of the spectrum as a movement.
struct Transient {
  double start_s = 0, end_s = 0;  ///< its first and last instant, the curve's time
  /// Its largest deviation from the detrended curve's mean (lightly smoothed),
  /// in the curve's unit: how large the movement is against the breaths.
  double excursion = 0;
};

struct RateEstimate {
  std::optional<double> rate_bpm;  ///< null: no significant periodicity in the band
  double peak_bpm = 0;             ///< the dominant peak, significant or not
  double amplitude = 0;            ///< peak-to-peak of the rate's sinusoid, the curve's unit
  /// The curve's sample-to-sample noise (sample_noise; the breath's lines:
  /// the power above that noise's own spectrum, first measured without them,
  /// within ±25 % of the dominant peak and its 2nd and 3rd harmonics):
  /// white, or correlated from sample to sample. Its spectrum is the floor
  /// every peak is judged against first, and the detection's noise. Its σ is
  /// sample_noise_sigma's; without a spectrum (a curve too short), white.
  SampleNoise noise;
  /// The peak's power ÷ the power that noise (σ and ρ) would have there.
  double significance = 0;
  double false_alarm = 1;  ///< chance of a peak this high from that noise alone, in the band
  /// The same chance against the fitted noise background (the sensor noise's
  /// shape + power law)
  /// instead of the white floor: drift and sway as noise too.
  double coloured_false_alarm = 1;
  double contrast = 0;  ///< the peak's power ÷ the median power within ±60 % of its rate
  /// The peak is significant to max_false_alarm_alone against both the
  /// white floor and the median power around it (as noise of any colour
  /// would have there): enough to report the rate from the spectrum alone.
  bool robust = false;
  /// The strongest sign of a fundamental below the rate: the lowest false
  /// alarm of a local peak near f/2 or f/3, its power alone against the
  /// fitted noise background; 1 when there is none.
  double subharmonic_false_alarm = 1;
  /// The largest share of the rate's power held by a peak near f/2 or f/3
  /// that is a rhythm against the sensor's own noise (its power alone, to
  /// max_false_alarm, and min_peak_contrast × the power around it); 0 when
  /// none. A fundamental that drift or a movement lifting the fitted
  /// background may hide from subharmonic_false_alarm, and that a harmonic
  /// taken for the rate leaves in the spectrum.
  double subharmonic_share = 0;
  double subharmonic_bpm = 0;  ///< that peak's rate; 0 when none
  /// The noise background the peak is judged against (white + power law):
  /// its exponent, and its white part ÷ the curve's sample-to-sample white.
  double background_alpha = 0, background_white = 0;
  bool searched = false;   ///< the curve was long and fine enough to search the band
  double transient_s = 0;  ///< seconds of the curve gated out as movement
  /// Where: each gated span (the movement and the second around it).
  std::vector<Transient> transients;
  std::string note;  ///< why there is no rate, or the sub-harmonic chosen
};

/// curve: ≥ 8 samples, t increasing (resampled at its median interval), at
/// least two periods of min_bpm long (30 s by default; shorter: no rate). The
/// periodogram (linear trend and a 30 s moving mean removed, Hann window) is
/// searched over the band up to 0.4 × the sampling rate. Its highest peak is
/// the rate when it is significant against the curve's own sample-to-sample
/// noise (`noise`: white, or correlated where the residuals show it) and
/// stands out of the power around it (min_peak_contrast); a breath whose rate
/// wanders spreads its power, so the neighbourhood alone would not do.
/// Sub-harmonics and rival rhythms are judged against a noise background
/// fitted to the whole periodogram (that noise's shape + power law, Whittle's likelihood,
/// peaks trimmed: detail/noise_background.h), so that posture drift at the
/// band's low end is not taken for a rhythm.
RateEstimate estimate_rate(const std::vector<VolumeSample>& curve, const RateOptions& options = {});

}  // namespace breathcam
