#include "breath/breath_fit.h"

#include "breath/detail/breath_fit_start.h"
#include "breath/detail/breath_model.h"
#include "breath/detail/run_solve.h"
#include "breath/detail/vuong.h"
#include "io/detail/median.h"
#include "io/error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <tuple>
#include <utility>

namespace breathcam {

namespace {

using namespace detail;  // the model's slots and templates

// The pause share a pause's own start searches with (ventilators' pauses are 10–30 % of IT).
constexpr double kStartPause = 0.3;
// The χ² per sample below which a run's fit is taken to explain its samples
// (the residuals noise-like), for the choice of its expiration's kind.
constexpr double kMaxChi2PerSample = 1.5;
// How consistently the cosine fall must fit a run better than the passive
// expiration (Vuong's z, a standard normal when the two fit equally well):
// one-sided, 2.3 %.
constexpr double kMinVuongZ = 2;

// The inspiratory flow's parameters a fit used, for Akaike's count: κ and w
// each where it lies inside its bounds and acts (κ does nothing at w = 1; w
// counts only where it was free, mix_free). At a bound a parameter is one of
// the nested shapes (constant flow is κ = 0, w = 0; sinusoidal w = 1), and
// counting it would make that shape pay for a freedom it did not use.
double flow_parameters(const Shape& shape, bool mix_free) {
  constexpr double kInside = 1e-3;
  const double w = shape[kMix], kappa = shape[kKappa];
  const bool w_inside = mix_free && w > kInside && w < 1 - kInside;
  const bool kappa_acts = kappa > kInside && w < 1 - kInside;
  return (w_inside ? 1 : 0) + (kappa_acts ? 1 : 0);
}

// Breath j's inspired volume (its rise) and expired volume (from its peak to
// the model's value at the next onset).
std::pair<double, double> breath_volumes(const Params& p, const Shape& shape, int j) {
  const auto& q = p[j];
  return {q[kRise], q[kLevel] + q[kRise] - breath_value(q.data(), shape.data(), p[j + 1][kT0])};
}

double median_interval(const std::vector<VolumeSample>& curve) {
  std::vector<double> d;
  for (size_t i = 1; i < curve.size(); ++i) d.push_back(curve[i].t_s - curve[i - 1].t_s);
  return median(d);
}

// The fit's bias in a run's noise, measured by the parametric bootstrap
// (Efron and Tibshirani 1993, ch. 10): the fitted model's curve, each sample
// as the fit models it (taps included), plus fresh white noise of the σ the
// run's residuals show, each draw started by the same search on its own
// samples and solved as the fit was; the draws' mean departure from the fit
// estimates the fit's bias at this noise, which is taken off: inspired and
// expired volumes by their ratio summed over the run, IT by its mean shift.
// (Solved from the fit itself, the draws took off about 60 % of the bias:
// the search's start is part of the estimator.) Only where the flow
// profile is given, so that the fit frees no shape parameter that the draws
// would have to reproduce; the pause and the braking, chosen between
// solves, are held at the fit's (docs/breath.md, "The fit's bias taken off").
struct RunBias {
  double insp_ratio = 1, exp_ratio = 1, it_s = 0;
};

RunBias run_bias(const std::vector<VolumeSample>& curve, double ta, double tb, double sigma,
                 const Params& p, const Shape& shape, const BreathFitOptions& o,
                 const std::vector<BreathGuess>& guesses, size_t first_guess, double dt,
                 std::vector<VolumeSample>& scratch) {
  const int m = static_cast<int>(p.size()) - 1;
  RunBias out;
  const bool shape_given = o.flow == FlowProfile::Constant || o.flow == FlowProfile::Sinusoidal;
  if (o.bias_draws <= 0 || m < 1 || !shape_given) return out;
  const auto [first, end] = samples_within(curve, ta, tb);
  std::vector<VolumeSample> model(first, end);
  const std::vector<double> r = residuals_within(curve, ta, tb, sigma, p, shape);
  for (size_t i = 0; i < model.size(); ++i) model[i].volume_ml += r[i] * sigma;
  // The draws' noise is the residuals' (each breath's five parameters taken
  // from their degrees of freedom), as a regression's bootstrap takes it:
  // the curve's own σ from neighbouring samples also holds some of a
  // coarsely sampled breath (7 fps), which would make the draws too noisy.
  double ss = 0;
  for (double x : r) ss += x * x * sigma * sigma;
  const double dof = static_cast<double>(r.size()) - 5.0 * m;
  if (dof < 10) return out;
  const double noise = std::sqrt(ss / dof);
  std::vector<double> rise;
  for (int j = 0; j < m; ++j) rise.push_back(std::abs(p[j][kRise]));
  if (!(median(rise) < o.bias_max_snr * noise)) return out;
  std::vector<std::pair<double, double>> fitted;
  for (int j = 0; j < m; ++j) fitted.push_back(breath_volumes(p, shape, j));
  BreathFitOptions held = o;
  held.flow = FlowProfile::Constant;  // κ and w held; pause and braking held below
  // Seeded by the run's place, so that the same curve gives the same figures.
  std::mt19937_64 rng(0x9e3779b97f4a7c15ull + 1000003ull * first_guess);
  std::normal_distribution<double> gauss(0, noise);
  double insp = 0, insp_fit = 0, exp = 0, exp_fit = 0, dti = 0;
  int solved = 0;
  // The draws go into a copy of the whole curve (the start's search reads
  // the samples around the run too), made once a fit, restored after; the
  // solve reads the same samples of it, [ta, tb], as the fit read of the curve.
  if (scratch.empty()) scratch = curve;
  const size_t i0 = static_cast<size_t>(first - curve.begin());
  BreathFitOptions start_o = o;  // the start's search with the run's kind of flow
  start_o.flow = shape[kMix] >= 0.5 ? FlowProfile::Sinusoidal : FlowProfile::Constant;
  for (int b = 0; b < o.bias_draws; ++b) {
    for (size_t i = 0; i < model.size(); ++i)
      scratch[i0 + i].volume_ml = model[i].volume_ml + gauss(rng);
    // The draw's own start, by the same search, as the fit had its own.
    Params q;
    Shape q_shape;
    start_run(scratch, guesses, first_guess, m, dt, shape[kPause], shape[kFall] > 0.5, start_o, q,
              q_shape);
    q_shape = shape;
    // Weighed with the fit's σ, as the fit was (its priors against its samples).
    if (!std::isfinite(solve_run(scratch, ta, tb, sigma, q, q_shape, held, false, false))) continue;
    for (int j = 0; j < m; ++j) {
      const auto [qi, qe] = breath_volumes(q, q_shape, j);
      insp += qi, exp += qe, insp_fit += fitted[j].first, exp_fit += fitted[j].second;
      dti += (std::exp(q[j][kLogTi]) - std::exp(p[j][kLogTi])) / m;
    }
    ++solved;
  }
  for (size_t i = 0; i < model.size(); ++i) scratch[i0 + i].volume_ml = curve[i0 + i].volume_ml;
  if (solved == 0 || !(insp_fit > 0) || !(exp_fit > 0)) return out;
  // A ratio far from 1 is not a small bias to take off but a fit that the
  // noise moves wholesale: left as fitted.
  if (!(std::abs(insp / insp_fit - 1) < 0.5 && std::abs(exp / exp_fit - 1) < 0.5)) return out;
  out.insp_ratio = insp / insp_fit;
  out.exp_ratio = exp / exp_fit;
  out.it_s = dti / solved;
  return out;
}

}  // namespace

FlowProfile parse_flow_profile(const std::string& name) {
  if (name == "auto") return FlowProfile::Auto;
  if (name == "constant") return FlowProfile::Constant;
  if (name == "decelerating") return FlowProfile::Decelerating;
  if (name == "sinusoidal") return FlowProfile::Sinusoidal;
  throw Error("inspiratory flow \"" + name +
              "\": expected auto, constant, decelerating or sinusoidal");
}

namespace {
std::vector<FittedBreath> fit_breaths_from_zero(const std::vector<VolumeSample>& curve,
                                                const std::vector<BreathGuess>& guesses,
                                                double noise_ml, const BreathFitOptions& o);
}  // namespace

std::vector<FittedBreath> fit_breaths(const std::vector<VolumeSample>& curve,
                                      const std::vector<BreathGuess>& guesses, double noise_ml,
                                      const BreathFitOptions& o) {
  if (!o.enabled || guesses.empty() || curve.size() < 8)
    return std::vector<FittedBreath>(guesses.size());
  // The fit's times from the curve's first sample: the solver's tolerances
  // are relative to its parameters' size, and onsets of about 1.8e9 s (a
  // recording stamped in Unix time) stopped it some seconds early.
  const double t_ref = curve.front().t_s;
  std::vector<VolumeSample> shifted = curve;
  for (VolumeSample& s : shifted) s.t_s -= t_ref;
  std::vector<BreathGuess> g = guesses;
  for (BreathGuess& b : g) b.t_start_s -= t_ref, b.t_peak_s -= t_ref, b.t_end_s -= t_ref;
  std::vector<FittedBreath> out = fit_breaths_from_zero(shifted, g, noise_ml, o);
  for (FittedBreath& f : out) f.t_start_s += t_ref, f.t_peak_s += t_ref, f.t_end_s += t_ref;
  return out;
}

namespace {
std::vector<FittedBreath> fit_breaths_from_zero(const std::vector<VolumeSample>& curve,
                                                const std::vector<BreathGuess>& guesses,
                                                double noise_ml, const BreathFitOptions& o) {
  std::vector<FittedBreath> out(guesses.size());
  const double sigma = std::max(noise_ml, 1e-9);
  const double dt = median_interval(curve);
  // Runs of adjacent breaths: one shares its end trough with the next's start.
  struct Run {
    size_t first = 0, count = 0;
  };
  std::vector<Run> runs;
  for (size_t i = 0; i < guesses.size(); ++i) {
    const bool adjacent = i > 0 && std::abs(guesses[i].t_start_s - guesses[i - 1].t_end_s) <
                                       0.05 * (guesses[i].t_end_s - guesses[i].t_start_s);
    if (adjacent)
      ++runs.back().count;
    else
      runs.push_back({i, 1});
  }
  std::vector<VolumeSample> scratch;  // run_bias's draws (a copy of the curve, once needed)
  for (const Run& run : runs) {
    const int m = static_cast<int>(run.count);
    Params p;
    Shape shape;
    start_run(curve, guesses, run.first, m, dt, 0, false, o, p, shape);
    const BreathGuess& last = guesses[run.first + m - 1];
    // The samples fitted: a quarter of an inspiration before the first onset
    // and after the last trough (fixed, so that the objective compares).
    const double ta = p[0][kT0] - 0.25 * std::exp(p[0][kLogTi]);
    const double tb = last.t_end_s + 0.25 * std::exp(p[m - 1][kLogTi]);
    // Started without a pause and with one: a pause's plateau and a corner
    // are separate basins of the least squares (see the paused start below).
    double cost = solve_run(curve, ta, tb, sigma, p, shape, o, false);
    const double cost_free = cost;
    bool sinusoidal_kept = false;
    // The flow shape's two parameters (κ, w) are the run's: fitted in noise,
    // they trade against every breath's corners at once, and the run's IT
    // with them. So the nested shape nearest the free fit, sinusoidal flow
    // (w = 1, no shape parameter), solved from its own start, is kept unless
    // the free shape fits better by more than its two parameters' worth
    // (Akaike: the cost falls by more than 2). (The free solve can also stop
    // at the bound w = 1, where κ does nothing, short of that shape's best.)
    // The run solved again with sinusoidal inspiration, from its own start,
    // with the passive or the cosine expiration.
    BreathFitOptions o_sin = o;
    o_sin.flow = FlowProfile::Sinusoidal;
    const auto solve_sinusoidal = [&](bool cosine_fall, Params& q, Shape& q_shape) {
      start_run(curve, guesses, run.first, m, dt, 0, cosine_fall, o_sin, q, q_shape);
      return solve_run(curve, ta, tb, sigma, q, q_shape, o_sin, false);
    };
    if (o.flow == FlowProfile::Auto && shape[kMix] >= 0.5) {
      Params p_sin;
      Shape shape_sin;
      const double c = solve_sinusoidal(false, p_sin, shape_sin);
      if (c <= cost + 2) cost = c, p.swap(p_sin), shape = shape_sin, sinusoidal_kept = true;
    }
    // Expiration that is not passive: a raised-cosine fall, whose flow starts
    // at zero (inspiratory muscles braking it, a crank-driven phantom, a
    // sinusoidal belt curve). An exponential from the peak starts at its
    // largest flow; fitted to such a fall it puts the peak where the fall is
    // already steep (IT +0.25–0.5 s, Vt +5–10 % at 10–50 mL noise on 500 mL).
    // A ventilator's expiration is passive, so this is tried only where the
    // flow is not a ventilator's (w ≥ 0.5: sinusoidal inspiration). The two
    // kinds are not nested and have as many parameters: the cosine is taken
    // when Vuong's test says it fits the run's samples better consistently,
    // not by the few samples of an artefact; the passive kind, the
    // physiology's default, stays otherwise.
    bool cosine_kept = false, brake_kept = false, paused_kept = false;
    const auto [first_sample, end_sample] = samples_within(curve, ta, tb);
    const double samples = static_cast<double>(end_sample - first_sample);
    // Only a model that explains the run can be told from another by its
    // fit: where a movement or an artefact leaves both far above the noise
    // (χ² per sample 3 with a movement in the run), the one that absorbs
    // more of it wins for that reason alone. So a model taken for its fit
    // must leave noise-like residuals, χ² per sample at most 1.5 (rms 1.22 σ:
    // the per-sample σ is itself an estimate).
    const auto explains = [&](double c) { return 2 * c <= kMaxChi2PerSample * samples; };
    // A nested parameter's worth by the Bayesian information criterion: the
    // cost, half the χ², falls by more than ½ ln n (n the run's samples).
    const double parameter_worth = 0.5 * std::log(std::max(2.0, samples));
    const bool spontaneous =
        (o.flow == FlowProfile::Auto || o.flow == FlowProfile::Sinusoidal) && shape[kMix] >= 0.5;
    if (spontaneous) {
      Params p_cos;
      Shape shape_cos;
      const double cost_cos = solve_sinusoidal(true, p_cos, shape_cos);
      // Each fit's residuals, for Vuong's tests below (each taken once).
      const auto residuals = [&](const Params& q, const Shape& q_shape) {
        return residuals_within(curve, ta, tb, sigma, q, q_shape);
      };
      const std::vector<double> r_kept = residuals(p, shape);
      std::vector<double> r_cos;
      bool cosine_wins = explains(cost_cos);
      if (cosine_wins) r_cos = residuals(p_cos, shape_cos);
      cosine_wins = cosine_wins && vuong_z(r_kept, r_cos) > kMinVuongZ;
      // Braked expiration: in quiet spontaneous breathing the inspiratory
      // muscles stay active into expiration and release over a few tenths of
      // a second, so the expiratory flow rises from zero to its peak (tPTEF/tE
      // 0.2–0.5 in healthy adults) instead of starting at its largest. The
      // passive fit bends its peak into that rounded top: IT −0.1…−0.15 s
      // noise-free, +0.15…+0.25 s and Vt +5 % at 10 mL noise on 500 mL, on
      // falls whose flow peaks 0.2–0.3 of the way through. The braking β is
      // one parameter of the run, nested (β = 0 is passive).
      //
      // Solved from two starts: the fit kept so far, and the cosine fall's fit
      // (a rounded top already) as a braked fall of about its shape.
      Params p_brake = p;
      Shape shape_brake = shape;
      shape_brake[kBrake] = 1;
      double c = solve_run(curve, ta, tb, sigma, p_brake, shape_brake, sinusoidal_kept ? o_sin : o,
                           false, true);
      if (std::isfinite(cost_cos)) {
        Params q = p_cos;
        Shape q_shape = shape_cos;
        q_shape[kFall] = 0, q_shape[kBrake] = 2;
        for (auto& b : q) b[kLogTau] -= std::log(4.0);  // released over half the fall
        q[0][kSlope] = q[0][kLevel] - 0.05 * std::abs(q[0][kRise]);
        const double c2 = solve_run(curve, ta, tb, sigma, q, q_shape, o_sin, false, true);
        if (c2 < c) c = c2, p_brake.swap(q), shape_brake = q_shape;
      }
      // Braking against passive, nested. (1) The information criterion, the
      // fall in cost counted in units of the braked fit's own dispersion (its
      // χ² per sample, when over 1), as an F-test does when the noise's scale
      // is in doubt: a movement or an artefact in the run inflates both fits'
      // costs, and the little of it that any extra freedom absorbs does not
      // count as evidence, while a curve no family fits exactly (low noise,
      // real breathing) can still take the better one. (2) Vuong's test with
      // that parameter's worth taken off, z > 2, as for the cosine: the
      // braked fall moves every peak, and the peaks are change points, whose
      // likelihood ratio has heavier tails than χ²'s: on the sweep's passive
      // spontaneous adults (15 fps, SNR 3–5) (1) alone took the braking in 3
      // runs of 21 (gains of 5 in cost, Vuong's z −0.1 and 0.7, IT −0.04 s).
      const double dispersion = std::max(1.0, 2 * c / samples);
      bool brake_wins = (cost - c) / dispersion > parameter_worth;
      std::vector<double> r_brake;
      if (brake_wins) r_brake = residuals(p_brake, shape_brake);
      brake_wins = brake_wins && vuong_z(r_kept, r_brake, parameter_worth) > kMinVuongZ;
      // Braking against the cosine fall, not nested and one parameter more:
      // Vuong's test, that parameter's worth taken off.
      const bool brake_over_cosine =
          brake_wins && (!cosine_wins || vuong_z(r_cos, r_brake, parameter_worth) > kMinVuongZ);
      if (brake_over_cosine)
        cost = c, p.swap(p_brake), shape = shape_brake, brake_kept = true;
      else if (cosine_wins)
        cost = cost_cos, p.swap(p_cos), shape = shape_cos, cosine_kept = true;
    }
    // A pause is a ventilator's; a braked fall it must beat.
    if (o.flow != FlowProfile::Sinusoidal && !cosine_kept) {
      Params p_paused;
      Shape shape_paused;
      start_run(curve, guesses, run.first, m, dt, kStartPause, false, o, p_paused, shape_paused);
      const double c = solve_run(curve, ta, tb, sigma, p_paused, shape_paused, o, true);
      // A plateau is seen when two samples at least lie on it, whatever the
      // sampling's phase: two sample gaps. One sample on a short flat top
      // cannot tell it from a corner that the cameras' interpolation and the
      // noise have rounded (a 100 mL volume-control breath at 30 fps took a
      // pause of 1.4 gaps, and Vt 3.5 % low; docs/breath.md).
      std::vector<double> ti;
      for (int j = 0; j < m; ++j) ti.push_back(std::exp(p_paused[j][kLogTi]));
      const bool seen = shape_paused[kPause] * median(ti) >= 2 * dt;
      // The paused basin is the free shape plus a pause; it is taken when it
      // fits better than the fit kept so far by more than the pause's worth by
      // the Bayesian information criterion (3 for a minute at 7 fps) and,
      // against a sinusoidal fit kept, also by the free shape's two
      // parameters' (Akaike's 2, as above). Akaike's 1 for the pause let noise
      // settle in spurious plateaus: a separate basin, searched on purpose,
      // is found more often than a nested parameter's chance would say.
      double bar = sinusoidal_kept ? std::min(cost_free, cost - 2) : cost_free;
      if (brake_kept) bar = std::min(bar, cost);
      if (seen && c < bar - parameter_worth)
        cost = c, p.swap(p_paused), shape = shape_paused, paused_kept = true;
    }
    if (!std::isfinite(cost)) continue;
    // The other kind of flow, from its own start: how far the figures depend
    // on a choice the samples may not settle (docs/breath.md, "The
    // inspiratory shape in noise"). Its evidence against the kept fit by
    // Akaike, each fit's shape parameters counted (the free shape's κ and w,
    // decelerating flow's κ, a pause, a braking).
    Params p_other;
    Shape shape_other{};
    double other_weight = 0;
    bool have_other = false;
    const bool other_sinusoidal = shape[kMix] < 0.5;
    if (o.flow == FlowProfile::Auto && o.compare_flow_shapes) {
      const double kept_parameters =
          flow_parameters(shape, !(sinusoidal_kept || cosine_kept) && !paused_kept) +
          (paused_kept ? 1 : 0) + (brake_kept ? 1 : 0);
      BreathFitOptions o_other = o;
      o_other.flow = other_sinusoidal ? FlowProfile::Sinusoidal : FlowProfile::Decelerating;
      start_run(curve, guesses, run.first, m, dt, 0, false, o_other, p_other, shape_other);
      const double c = solve_run(curve, ta, tb, sigma, p_other, shape_other, o_other, false);
      have_other = std::isfinite(c);
      if (have_other) {
        const double gap = (c + (other_sinusoidal ? 0 : flow_parameters(shape_other, false))) -
                           (cost + kept_parameters);
        other_weight = 1 / (1 + std::exp(std::clamp(gap, -50.0, 50.0)));
      }
    }
    const RunBias bias =
        run_bias(curve, ta, tb, sigma, p, shape, o, guesses, run.first, dt, scratch);
    for (int j = 0; j < m; ++j) {
      FittedBreath& f = out[run.first + j];
      if (have_other) {
        const auto [insp, exp] = breath_volumes(p_other, shape_other, j);
        f.other_flow_vt_ml = 0.5 * (insp + exp);
        f.other_flow_it_s = std::exp(p_other[j][kLogTi]);
        f.other_flow_weight = other_weight;
        f.other_flow_sinusoidal = other_sinusoidal;
      }
      const auto& q = p[j];
      f.t_start_s = q[kT0];
      f.t_peak_s = q[kT0] + std::exp(q[kLogTi]);
      f.t_end_s = p[j + 1][kT0];
      std::tie(f.insp_ml, f.exp_ml) = breath_volumes(p, shape, j);
      // The fit's own bias in this run's noise, taken off (run_bias).
      f.insp_ml /= bias.insp_ratio, f.exp_ml /= bias.exp_ratio;
      f.t_peak_s -= bias.it_s;
      f.tau_s = std::exp(q[kLogTau]);
      f.kappa = shape[kKappa];
      f.sinusoidal_share = shape[kMix];
      f.pause_share = shape[kPause];
      f.cosine_fall = shape[kFall] > 0.5;
      f.brake_s = f.cosine_fall ? 0 : shape[kBrake] * f.tau_s;
      int n = 0;
      const double ss = sum_squares_between(curve, p, shape, j, &n);
      f.fit_rms_ml = n > 0 ? std::sqrt(ss / n) : 0;
      // The fit refines the breath the detection found; it does not find
      // another. A peak moved by more than max_peak_shift of the breath's
      // period, or a breath the model leaves max_rms_sigma × the noise
      // unexplained (a movement's edge, a cough), keeps its local fits.
      const BreathGuess& g = guesses[run.first + j];
      const double period = g.t_end_s - g.t_start_s;
      f.ok = n >= 4 && f.t_start_s < f.t_peak_s && f.t_peak_s < f.t_end_s &&
             std::abs(f.t_peak_s - g.t_peak_s) <= o.max_peak_shift * period &&
             f.fit_rms_ml <= o.max_rms_sigma * sigma;
    }
  }
  return out;
}
}  // namespace

}  // namespace breathcam
