#pragma once
/// Whole-breath least-squares fit (issue 12): every sample of a breath
/// informs its tidal volume and its times. A run of adjacent breaths is fitted
/// at once by a continuous piecewise model of respiratory mechanics:
///
///   inspiration, t0 ≤ t < t0 + ti:  V = L + A · g((t − t0) / ti)
///   expiration,  t0 + ti ≤ t < t0′: V = E + (L + A − E) · e^(−(t − t0 − ti) / τ)
///
/// where t0′ is the next breath's onset and its level L′ continues this
/// breath's expiration there. Expiration is passive in ventilated and quiet
/// spontaneous breathing alike: the single-compartment lung empties
/// exponentially with τ = R·C towards E (the next inspiration may cut it
/// short). The inspiratory flow profile is one family, shared by the run's
/// breaths (a ventilator's setting, a patient's pattern), its two parameters
/// fitted with the rest:
///   g(x) = (1 − w)·(1 − e^(−κx)) / (1 − e^(−κ)) + w·(1 − cos πx) / 2
/// (g(0) = 0, g(1) = 1; κ ≥ 0, 0 ≤ w ≤ 1): w = 0, κ = 0 is constant flow
/// (volume control), κ > 0 decelerating flow (pressure control), w = 1
/// sinusoidal flow (spontaneous breathing). A nested family needs no choice
/// between models, which in noise would follow the noise and bias the corners.
/// The run may end each inspiration with a pause (a ventilator's setting): g
/// over the first 1 − π of ti, the volume held for the rest; IT = ti includes
/// it. π has a prior towards none and its own start (docs/breath.md).
/// Where the inspiratory flow is not a ventilator's (sinusoidal), two more
/// expirations are tried, whose flow starts at zero instead of at its largest:
/// - braked: the passive lung driven by the inspiratory muscles' pressure
///   released linearly over β·τ (quiet spontaneous breathing): the share left
///   s after the peak is 1 − (x + e^(−x) − 1)/β while the release lasts and
///   e^(−x)·(e^β − 1)/β after (x = s/τ); β ≥ 0 is the run's, nested (β = 0 is
///   passive), and is kept by the information criterion (BIC's ½ ln n, the
///   fall in cost counted in the fit's own dispersion);
/// - a raised-cosine fall, V = E + (L + A − E)·(1 + cos(π·s/te))/2 over a
///   duration te (then E held): a crank-driven phantom, a belt's sinusoid;
///   not nested, kept when Vuong's test says it fits the run better
///   consistently (z > 2).
/// Before the run's first onset the curve is the previous expiration's tail
/// (the first breath's τ); after its last trough, the next inspiration's start
/// (the last breath's ti, the run's shape). Each breath's least squares is
/// started by a search (its onset and peak on a grid, the levels solved
/// exactly), not at the guesses alone. docs/breath.md has the measurements.
#include <limits>
#include <string>
#include <vector>

#include "io/types.h"

namespace breathcam {

/// The inspiratory flow profile, when it is known (a ventilator's mode is on
/// its screen): Auto fits the family's w and κ; the others hold them.
enum class FlowProfile {
  Auto,          ///< fitted (w, κ free)
  Constant,      ///< volume control: w = 0, κ = 0
  Decelerating,  ///< pressure control: w = 0, κ ≥ 0 fitted
  Sinusoidal,    ///< spontaneous breathing: w = 1
};

/// "auto", "constant", "decelerating", "sinusoidal"; throws Error otherwise.
FlowProfile parse_flow_profile(const std::string& name);

struct BreathFitOptions {
  /// false: each breath's figures from the local extremum fits alone
  /// (`--no-breath-fit`).
  bool enabled = true;
  /// How far (in noise σ) a breath's onset level may sit from where the
  /// previous expiration's model arrives (a soft continuity constraint).
  double continuity_sigma = 0.1;
  /// Where the inspiratory shape is known, it is not fitted (`--inspiratory-flow`).
  /// With few samples an inspiration and the same sampling phase in every
  /// breath (7 fps at 20 /min: 21 samples a period, exactly), the shape and
  /// the corners' places trade against each other, and Vt with them.
  FlowProfile flow = FlowProfile::Auto;
  /// A fitted breath whose peak moved by more than this share of its period
  /// from the detection's, or whose samples lie more than max_rms_sigma ×
  /// the per-sample noise from the model (rms), keeps its local fits.
  double max_peak_shift = 0.2;
  double max_rms_sigma = 2;
  /// The breaths of a run share a typical inspiratory time and expiratory
  /// time constant: each breath's log IT and log τ have a Gaussian prior of
  /// this SD about the run's own (fitted) value, a hierarchical model whose
  /// maximum a posteriori is the fit. In noise, a free corner follows the
  /// noise and lifts the peak; the run's other breaths hold it. With clear
  /// breaths the data outweigh it. 0: no pooling. (Breath-to-breath IT varies
  /// by 10–20 % in quiet breathing and hardly at all on a ventilator.)
  double ti_spread = 0.15;
  double tau_spread = 0.3;
  /// The SD of the prior on the run's end-inspiratory pause (a share of the
  /// inspiratory time, half-normal about none). A ventilator's pause, when
  /// set, is 10–30 % of it and shows in many samples, which outweigh a prior
  /// of that width; a pause shorter than a sample gap cannot be seen, and the
  /// prior makes it none. (An SD of 0.05 held real pauses short: paused
  /// breaths' Vt +8 % at 7 fps, SNR 10.)
  double pause_prior = 0.2;
  int max_iterations = 50;  ///< of the least-squares solve of a run
  /// Under FlowProfile::Auto, each run is also fitted with the other kind of
  /// inspiratory flow (sinusoidal where the kept fit's flow is a
  /// ventilator's, decelerating where it is sinusoidal), so that the
  /// analysis can say when the curve does not settle the flow and the
  /// figures depend on it (FittedBreath::other_flow_*). One solve more a run.
  bool compare_flow_shapes = true;
  /// Where the flow profile is given (constant or sinusoidal: no shape
  /// parameter fitted), the fit's own bias in the run's noise is measured and
  /// taken off: the fitted run's curve with this many fresh draws of white
  /// noise of its residuals' σ, each started and solved again as the fit was
  /// (a parametric bootstrap); the breaths' volumes are divided by the draws'
  /// mean ratio to the fit, their IT moved by the draws' mean shift. 0: off
  /// (`--no-bias-correction`). Under a fitted shape the shape's own freedom
  /// offsets part of the breaths' bias, which draws with the shape held do
  /// not see (docs/breath.md, "The fit's bias taken off").
  int bias_draws = 10;
  /// Only runs whose median breath rises by less than this many σ: there
  /// the bias is a few percent (+2 % at 5 σ, +7 % at 3 σ on a 10 mL
  /// ventilator breath at 15 fps); at 10 σ it is under 1 %, and taking it off
  /// added about as much scatter as it removed (bench/breath_fit_bias).
  double bias_max_snr = 6;
};

/// A breath as the analysis first found it: trough, peak and end trough,
/// times (s) and volumes (the curve's unit, mL).
struct BreathGuess {
  double t_start_s = 0, t_peak_s = 0, t_end_s = 0;
  double v_start = 0, v_peak = 0, v_end = 0;
};

/// The fitted breath. t_start_s is the onset t0, t_peak_s = t0 + ti, t_end_s
/// the next onset (or the run's last trough); insp_ml = A, exp_ml = L + A −
/// the model's value at t_end_s.
struct FittedBreath {
  double t_start_s = 0, t_peak_s = 0, t_end_s = 0;
  double insp_ml = 0, exp_ml = 0;
  double tau_s = 0;             ///< the expiratory time constant τ, or the cosine fall's duration
  double kappa = 0;             ///< the run's flow decay κ over an inspiration
  double sinusoidal_share = 0;  ///< the run's w: 0 exponential-family flow, 1 sinusoidal
  double pause_share = 0;       ///< the run's π: the end-inspiratory pause's share of IT
  bool cosine_fall = false;     ///< the run's expiration: a raised-cosine fall, not passive
  double brake_s =
      0;  ///< passive expiration: the muscles' release time (β·τ), 0 when released at once
  double fit_rms_ml = 0;  ///< rms of the samples about the model over [t_start, t_end)
  /// compare_flow_shapes: the breath's Vt ((insp + exp) / 2, mL) and IT (s)
  /// from its run fitted with the other kind of flow, and that fit's Akaike
  /// weight against the kept one (0–1: its share of the evidence, each fit's
  /// shape parameters counted). NaN and 0 where there is none.
  double other_flow_vt_ml = std::numeric_limits<double>::quiet_NaN();
  double other_flow_it_s = std::numeric_limits<double>::quiet_NaN();
  double other_flow_weight = 0;
  bool other_flow_sinusoidal = false;  ///< the other fit's flow is sinusoidal (else decelerating)
  bool ok = false;                     ///< false: failed or not trusted; keep the local fits
};

/// curve: samples in time order; guesses: breaths in time order, adjacent
/// ones sharing a trough (|t_end − next t_start| small) form one run;
/// noise_ml: the per-sample σ (the residuals' scale, and max_rms_sigma's).
/// Returns one FittedBreath per guess, in order; ok is false where the fit
/// failed or was not trusted.
std::vector<FittedBreath> fit_breaths(const std::vector<VolumeSample>& curve,
                                      const std::vector<BreathGuess>& guesses, double noise_ml,
                                      const BreathFitOptions& options = {});

}  // namespace breathcam
