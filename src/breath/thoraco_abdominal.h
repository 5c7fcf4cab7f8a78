#pragma once
/// Thoraco-abdominal asynchrony (issue 17): per breath, the phase angle by
/// which the abdomen's motion is displaced from the thorax's (0° together,
/// 180° paradoxical: the abdomen moves against the thorax), from two regional
/// volume curves sampled at the same instants.
///
/// Each region's breath, over its own period T = t_end − t_start, first loses
/// the whole curve's trend inside it: the line between the curve's levels at
/// t_start and t_end (a straight line fitted to the samples within ±T/8 of
/// each). It is then fitted by least squares to
///   v(t) = c0 + Σ_{k=1..K} a_k cos 2πku + b_k sin 2πku,   u = (t − t_start)/T,
/// K = `harmonics` (fewer when the breath has few samples), and the levels are
/// taken again with the fitted harmonics subtracted (twice), which removes
/// their bias at a trough's curvature. The trend is not a column of the fit:
/// over one period a line is a sawtooth, which a ramp-and-decay breath also
/// is, so the fit would take part of the breath's shape for trend (6–9° off
/// for a ventilator's breath) and its first harmonic's noise would grow ~2×.
/// Both methods read the fitted harmonics, not the samples: a breath is 10–30
/// samples at 7 fps and σ can be a third of its excursion, so loop crossings
/// and correlation peaks taken from the samples would follow the noise and the
/// sample grid. The fit assumes the breath is one period: onsets off by ±2 %
/// of T move the angle by up to ~2–3° and the excursions by up to ~4–7 %.
///
/// Lissajous (Konno & Mead 1967; Agostoni & Mognoni 1966; Allen et al. 1990,
/// "Thoracoabdominal asynchrony in infants with airflow obstruction"): the
/// loop of abdomen (x) against thorax (y) over the breath; φ = asin(m/s),
/// m the loop's width along the thorax axis where the abdomen is half-way
/// between its extremes, s the thorax's excursion; 180° − φ when the loop's
/// major axis slopes down (cov(x, y) < 0). Exact for two sinusoids.
///
/// Cross-correlation: the lag τ ∈ [−T/2, T/2) that maximises |R(τ)|, R the
/// circular cross-correlation of the two fitted breaths (abdomen lagging by τ),
/// found on a grid and refined by Newton's method (sub-sample, analytic);
/// φ = 360·|τ|/T where R > 0, 180° − 360·|τ|/T where R < 0 (anti-correlated:
/// paradoxical near τ = 0). A pure delay Δt gives φ = 360·Δt/T for any shape.
///
/// The reported angle (`phase_deg`, from which `relation` comes) is the
/// cross-correlation's: it measures the delay whatever the breath's shape,
/// while the loop's asin(m/s) equals it only for sinusoids (a ventilator's
/// ramp-and-decay breath delayed by Δt gives a loop angle that is not
/// 360·Δt/T), and it is read from the whole breath rather than one crossing
/// and two extremes, so noise moves it less (asin is steep near 90°). Prisk et
/// al. 2002 (Pediatr Pulmonol 34:462) found the same on simulated and animal
/// data: cross-correlation within ~5°, the loop off by up to 30°.
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace breathcam {

struct PhaseAngleOptions {
  double paradoxical_deg = 90;  ///< above: paradoxical (the abdomen moves against the thorax)
  /// Above (and ≤ paradoxical_deg): asynchronous; at or below: synchronous.
  /// 25°: the upper end of the phase angle in healthy small children, 3–25°
  /// (mean 11.5°) in Sivan, Deakers & Newth 1990 (Am Rev Respir Dis
  /// 142:540) and 0–24° in Sivan et al. 1991 (Pediatr Pulmonol 11:141).
  double asynchronous_deg = 25;
  int min_samples = 6;  ///< fewer samples in a breath: no angle (≥ 5)
  /// A gap in a breath's samples longer than this share of it (from its
  /// start to the first sample and from the last to its end included): no
  /// angle, the fit would extrapolate across it.
  double max_gap = 0.25;
  /// Harmonics of the breath's period fitted per breath; a breath of n samples
  /// gets at most max(1, (n − 3) / 2) of them, so that residuals are left.
  int harmonics = 2;
  /// A region "barely moves" in a breath when its fitted first harmonic is
  /// this likely (or more) to arise from its noise alone: no angle. χ² with 2
  /// degrees of freedom, from the harmonic's covariance (the fit's and the
  /// detrend's) and the region's σ. Measured on a motionless region in white
  /// noise: 0.4–0.9 % of breaths get an angle. At σ = a third of the
  /// excursion this keeps 98 % of 4 s breaths at 7 fps (1e-3 would keep 89 %).
  double max_false_alarm = 1e-2;
};

enum class PhaseRelation { Synchronous, Asynchronous, Paradoxical };

/// "synchronous", "asynchronous", "paradoxical".
const char* phase_relation_name(PhaseRelation relation);
/// The label of a phase angle (°, 0–180) at options' thresholds.
PhaseRelation phase_relation(double angle_deg, const PhaseAngleOptions& options = {});

/// One breath's thoraco-abdominal phase. Angles in degrees, 0–180; volumes in mL.
struct BreathPhase {
  double t_start_s = 0, t_end_s = 0;  ///< the breath as given
  int samples = 0;                    ///< samples in [t_start_s, t_end_s)
  /// Konno–Mead / Lissajous loop: asin(m/s), or 180° − asin(m/s) for a loop
  /// sloping down.
  std::optional<double> lissajous_deg;
  /// From the lag of the cross-correlation maximum, 360·lag/T folded to 0–180.
  std::optional<double> xcorr_deg;
  /// xcorr_deg before folding, in (−180°, 180°]: positive when the abdomen
  /// lags, about ±180° when it moves against the thorax. Average breaths on
  /// the circle with it, then fold: folding each breath first biases a mean
  /// near 0° or 180° inwards by the breaths' spread.
  std::optional<double> signed_deg;
  /// The reported angle: xcorr_deg (see above for why).
  std::optional<double> phase_deg;
  std::optional<PhaseRelation> relation;  ///< from phase_deg
  /// Each region's volume change over the breath: the fitted breath's
  /// peak-to-trough excursion (the trend removed), the same for both; 0 where
  /// the breath has too few samples to fit. Band-limited to K harmonics, it
  /// cuts a sharp peak (−15 % for a ramp-and-decay breath at K = 2), alike
  /// in both regions, so their ratio holds; noise raises it (+9 % at 7 fps,
  /// 4 s breaths, σ = a third of the excursion; +2 % at 30 fps).
  double thorax_ml = 0, abdomen_ml = 0;
  std::string note;  ///< why there is no angle; empty otherwise
};

/// One instant of the two regional volume curves (the columns of one curve).
struct RegionalSample {
  double t_s = 0;
  double thorax_ml = 0;
  double abdomen_ml = 0;
};

/// samples: strictly increasing t_s, finite volumes. breaths: [t_start_s,
/// t_end_s) intervals in time order, not overlapping (t_end_s = the next
/// onset, typically), as detected on the whole curve. Each region's noise σ is
/// estimated once from all breaths' fit residuals (median of the
/// leverage-standardised |residual| ÷ 0.6745: robust to a breath the model
/// does not fit, e.g. a movement). Returns one BreathPhase per breath, in
/// order. Throws std::invalid_argument (naming the index) on samples out of
/// time order or not finite, on breaths empty, overlapping or out of order,
/// and on options out of range.
std::vector<BreathPhase> thoraco_abdominal_phase(
    const std::vector<RegionalSample>& samples,
    const std::vector<std::pair<double, double>>& breaths, const PhaseAngleOptions& options = {});

}  // namespace breathcam
