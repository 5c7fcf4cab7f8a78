#include "breath/breath_fit.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "breath/breath_analysis.h"
#include "breath/detail/flow_check.h"
#include "breath/detail/vuong.h"
#include "curves.h"
#include "sim/breathing.h"

namespace breathcam {
namespace {

using test::sample;

// The simulator's breaths as first guesses, each time moved by up to ±2
// samples and each level by up to ±5 % of Vt (seeded): what the local
// extremum fits give on a clean curve, roughly.
std::vector<BreathGuess> guesses(const sim::BreathingCurve& c, double a, double b, double fps,
                                 unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> dt(-2 / fps, 2 / fps), dv(-0.05, 0.05);
  std::vector<BreathGuess> g;
  double shared_t = 0, shared_v = 0;  // adjacent breaths share their trough
  for (const auto& br : c.breaths()) {
    if (br.t_start_s < a || br.t_end_s() > b) continue;
    BreathGuess x;
    const bool adjacent = !g.empty() && std::abs(g.back().t_end_s - br.t_start_s) < 1e-9 + 2 / fps;
    x.t_start_s = adjacent ? shared_t : br.t_start_s + dt(rng);
    x.v_start = adjacent ? shared_v : 1000 + dv(rng) * br.vt_ml;
    x.t_peak_s = br.t_peak_s() + dt(rng);
    x.v_peak = 1000 + br.vt_ml * (1 + dv(rng));
    x.t_end_s = br.t_end_s() + dt(rng);
    x.v_end = 1000 + dv(rng) * br.vt_ml;
    shared_t = x.t_end_s, shared_v = x.v_end;
    g.push_back(x);
  }
  return g;
}

void expect_exact(const sim::BreathingCurve& c, double fps, bool sinusoidal,
                  const std::string& what, FlowProfile flow = FlowProfile::Auto,
                  bool cosine_fall = false, double sigma = 0.01) {
  // The braked fall's release time: every breath's, or none.
  const double brake = c.breaths().empty() ? 0 : c.breaths().front().brake_s;
  const auto curve = sample(c, 30, fps, 0, 1);
  const auto g = guesses(c, 1, 29, fps, 7);
  ASSERT_GE(g.size(), 4u) << what;
  BreathFitOptions o;
  o.flow = flow;
  const auto f = fit_breaths(curve, g, sigma, o);
  ASSERT_EQ(f.size(), g.size());
  size_t k = 0;
  for (const auto& br : c.breaths()) {
    if (br.t_start_s < 1 || br.t_end_s() > 29) continue;
    const FittedBreath& x = f[k++];
    ASSERT_TRUE(x.ok) << what << " breath " << k;
    EXPECT_NEAR(x.sinusoidal_share, sinusoidal ? 1 : 0, 1e-3) << what << " breath " << k;
    EXPECT_EQ(x.pause_share, 0) << what << " breath " << k;  // no pause taken where there is none
    EXPECT_EQ(x.cosine_fall, cosine_fall) << what << " breath " << k;
    EXPECT_NEAR(x.t_start_s, br.t_start_s, 1e-3) << what << " breath " << k;
    EXPECT_NEAR(x.t_peak_s, br.t_peak_s(), 1e-3) << what << " breath " << k;
    // The run's last trough is fitted against the start of a breath the run
    // does not hold, modelled with the last breath's IT: exact for the
    // ventilators, within 10 ms for spontaneous breaths (IT CV 8 %), 20 ms
    // where that trough is the flat meeting of a cosine or braked fall and a rise.
    EXPECT_NEAR(x.t_end_s, br.t_end_s(),
                k == g.size() ? (cosine_fall || brake > 0 ? 0.02 : 0.01) : 1e-3)
        << what << " breath " << k;
    EXPECT_NEAR(x.insp_ml, br.vt_ml, 1e-3 * br.vt_ml) << what << " breath " << k;
    EXPECT_NEAR(x.exp_ml, br.vt_ml, 1e-3 * br.vt_ml) << what << " breath " << k;
    // τ, or the cosine fall's duration (the whole expiration)
    const double tau = cosine_fall ? br.te_s : br.tau_s;
    EXPECT_NEAR(x.tau_s, tau, 0.02 * tau) << what << " breath " << k;
    EXPECT_NEAR(x.brake_s, brake, 0.02 * std::max(brake, tau)) << what << " breath " << k;
    EXPECT_LT(x.fit_rms_ml, 1e-3 * br.vt_ml) << what << " breath " << k;
  }
}

// 60 s of c at fps in noise, fitted from perturbed true guesses: the mean
// relative Vt error and IT error (s) over the breaths the fit trusts.
struct FitErrors {
  double vt = 0, it = 0;
  int n = 0, cosine = 0;  // breaths the fit trusts; of them, fitted with a cosine fall
  int braked = 0;         // … with a braked passive fall
  double brake_s = 0;     // their mean release time
};
FitErrors fit_errors(const sim::BreathingCurve& c, double fps, double noise, unsigned seed) {
  const auto curve = sample(c, 60, fps, noise, seed);
  const auto g = guesses(c, 1, 59, fps, seed);
  const auto f = fit_breaths(curve, g, noise, {});
  FitErrors e;
  size_t k = 0;
  for (const auto& br : c.breaths()) {
    if (br.t_start_s < 1 || br.t_end_s() > 59) continue;
    const FittedBreath& x = f[k++];
    if (!x.ok) continue;
    e.vt += x.insp_ml / br.vt_ml - 1, e.it += (x.t_peak_s - x.t_start_s) - br.ti_s, ++e.n;
    e.cosine += x.cosine_fall;
    e.braked += x.brake_s > 0, e.brake_s += x.brake_s;
  }
  if (e.n > 0) e.vt /= e.n, e.it /= e.n;
  if (e.braked > 0) e.brake_s /= e.braked;
  return e;
}

// On a noise-free curve the model family holds the truth: the fit finds it,
// from guesses a few samples and percent off, at 30 and at 7 fps (corners
// between samples). At 7 fps and 20 /min every breath is sampled at the same
// phase (21 samples a period): the flow profile and the corners' places then
// trade against each other (a fitted profile came out 79 % sinusoidal for
// constant flow), so there the profile is given, as a user who knows the
// ventilator's mode gives it.
// A recording stamped in Unix time (onsets about 1.8e9 s) is fitted as the
// same recording from 0: the solver's tolerances are relative to its
// parameters' size: before the fit took its times from the curve's first
// sample, this curve's Vt came out 481.9 mL for 496.3 from 0, IT 1.224 s for
// 1.212 (σ 20 mL, 30 fps).
TEST(BreathFit, UnixTimeStampsFitAsTimesFromZero) {
  const auto c = test::ventilator(500, 15, 1.2, 0.5, 0.21);
  const std::vector<VolumeSample> from_zero = sample(c, 60, 30, 20, 3);
  std::vector<VolumeSample> unix_time = from_zero;
  const double t0 = 1766563200;  // 2025-12-24T08:00:00Z
  for (VolumeSample& v : unix_time) v.t_s += t0;
  const BreathSummary a = analyse_breaths(from_zero), b = analyse_breaths(unix_time);
  ASSERT_TRUE(a.vt_ml && b.vt_ml && a.it_s && b.it_s);
  ASSERT_EQ(a.breaths.size(), b.breaths.size());
  EXPECT_NEAR(*b.vt_ml, *a.vt_ml, 0.002 * *a.vt_ml);
  EXPECT_NEAR(*b.it_s, *a.it_s, 0.002);
  for (size_t k = 0; k < a.breaths.size(); ++k)
    EXPECT_NEAR(b.breaths[k].t_peak_s - t0, a.breaths[k].t_peak_s, 0.002) << k;
}

TEST(BreathFit, VolumeControlExact) {
  sim::VentilatorSettings v;  // 500 mL, 20 /min, IT 0.9 s, τ 0.4 s
  const auto c = sim::BreathingCurve::ventilator(v, 32, 0.37);
  expect_exact(c, 30, false, "volume control 30 fps");
  expect_exact(c, 7, false, "volume control 7 fps", FlowProfile::Constant);
}

TEST(BreathFit, PressureControlExact) {
  sim::VentilatorSettings v;
  v.mode = sim::VentilationMode::PressureControl;
  v.insp_tau_s = 0.25;
  v.it_s = 1.0;
  const auto c = sim::BreathingCurve::ventilator(v, 32, 0.37);
  expect_exact(c, 30, false, "pressure control 30 fps");
  expect_exact(c, 7, false, "pressure control 7 fps", FlowProfile::Decelerating);
}

TEST(BreathFit, SpontaneousExact) {
  sim::SpontaneousSettings s;  // 40 /min, 30 mL, CV 10 %
  s.rr_bpm = 15;
  s.vt_ml = 400;
  s.it_s = 1.4;
  s.tau_s = 0.5;
  // Periods vary, so the sampling phase does: the profile is fitted at 7 fps too.
  for (double fps : {30.0, 7.0})
    expect_exact(sim::BreathingCurve::spontaneous(s, 32, 3), fps, true,
                 "spontaneous " + std::to_string(fps) + " fps");
}

// Expiration as a half cosine (flow rising from zero: braked, or a
// crank-driven phantom), breath-to-breath variation as in quiet breathing:
// the model holds it, so the fit is exact; an exponential fitted to it
// put the peak where the fall is already steep. The cosine is kept only where
// it explains the run (χ² per sample ≤ 1.5); the run's last trough meets a
// next inspiration modelled with the last breath's IT, inexact by design, and
// at 7 fps that alone is 0.025 mL rms: the stated noise σ here is 0.1 mL.
TEST(BreathFit, CosineFallExact) {
  sim::SpontaneousSettings s;
  s.rr_bpm = 15, s.vt_ml = 400, s.it_s = 1.6;
  s.expiration = sim::Expiration::HalfCosine;
  for (double fps : {30.0, 7.0})
    expect_exact(sim::BreathingCurve::spontaneous(s, 32, 3), fps, true,
                 "cosine fall " + std::to_string(fps) + " fps", FlowProfile::Auto, true, 0.1);
}

// Quiet spontaneous breathing whose expiration is braked: the muscles'
// pressure released over 0.5 s, so the expiratory flow peaks 0.5 s in
// (tPTEF/tE 0.2). The braked passive fall holds it exactly.
TEST(BreathFit, BrakedFallExact) {
  sim::SpontaneousSettings s;
  s.rr_bpm = 15, s.vt_ml = 400, s.it_s = 1.6, s.tau_s = 0.4, s.brake_s = 0.5;
  for (double fps : {30.0, 7.0})
    expect_exact(sim::BreathingCurve::spontaneous(s, 32, 3), fps, true,
                 "braked fall " + std::to_string(fps) + " fps");
}

// A ventilator's end-inspiratory pause (0.3 s of a 1.0 s inspiration): the
// model holds it, so the fit is exact again; the breath's peak is where
// expiration starts, so IT includes the pause, as the ventilator counts it.
// Before the pause was in the model the flow and the pause were fitted as one
// decelerating inspiration (demo pc03: Vt +1.2 %).
TEST(BreathFit, EndInspiratoryPauseExact) {
  sim::VentilatorSettings v;  // 500 mL, 20 /min
  v.it_s = 1.0;
  v.pause_s = 0.3;
  const auto c = sim::BreathingCurve::ventilator(v, 32, 0.37);
  for (double fps : {30.0, 7.0}) {
    const auto curve = sample(c, 30, fps, 0, 1);
    const auto g = guesses(c, 1, 29, fps, 7);
    ASSERT_GE(g.size(), 4u);
    BreathFitOptions o;
    o.flow = fps < 10 ? FlowProfile::Constant : FlowProfile::Auto;
    const auto f = fit_breaths(curve, g, 0.01, o);
    size_t k = 0;
    for (const auto& br : c.breaths()) {
      if (br.t_start_s < 1 || br.t_end_s() > 29) continue;
      const FittedBreath& x = f[k++];
      ASSERT_TRUE(x.ok) << fps << " fps breath " << k;
      EXPECT_NEAR(x.pause_share, br.pause_s / br.ti_s, 1e-3) << fps << " fps breath " << k;
      EXPECT_NEAR(x.t_start_s, br.t_start_s, 1e-3) << fps << " fps breath " << k;
      EXPECT_NEAR(x.t_peak_s, br.t_start_s + br.ti_s, 1e-3) << fps << " fps breath " << k;
      EXPECT_NEAR(x.insp_ml, br.vt_ml, 1e-3 * br.vt_ml) << fps << " fps breath " << k;
      EXPECT_NEAR(x.exp_ml, br.vt_ml, 1e-3 * br.vt_ml) << fps << " fps breath " << k;
    }
  }
}

// Two cameras half a frame apart at 7 fps: each sample is half the first
// camera's volume at t and half the second's, interpolated linearly between
// its frames at t ∓ 71 ms (what the volume stage does). That rounds every
// corner; the fit, told the mixture (VolumeSample::taps), is exact again,
// and without it Vt comes out low.
TEST(BreathFit, InterpolatedCamerasExact) {
  sim::VentilatorSettings v;  // 500 mL, 20 /min, IT 0.9 s, τ 0.4 s
  const auto c = sim::BreathingCurve::ventilator(v, 32, 0.37);
  const double fps = 7, lambda = 0.5, dt = 1 / fps;
  std::vector<VolumeSample> mixed, plain;
  for (const VolumeSample& s : sample(c, 30, fps, 0, 1)) {
    const std::vector<SampleTap> taps = {{0.0f, 0.5f},
                                         {static_cast<float>(-lambda * dt), 0.25f},
                                         {static_cast<float>((1 - lambda) * dt), 0.25f}};
    double v_mix = 0;
    for (const SampleTap& q : taps) v_mix += q.weight * (1000 + c.volume_ml(s.t_s + q.dt_s));
    mixed.emplace_back(s.t_s, v_mix, taps);
    plain.emplace_back(s.t_s, v_mix);
  }
  const auto g = guesses(c, 1, 29, fps, 7);
  BreathFitOptions o;
  o.flow = FlowProfile::Constant;
  // σ 1 mL: the rounded corners (a few mL) stay within the guard on rms.
  const auto with = fit_breaths(mixed, g, 1, o), without = fit_breaths(plain, g, 1, o);
  ASSERT_EQ(with.size(), g.size());
  double low = 0;
  for (size_t k = 0; k + 1 < g.size(); ++k) {
    ASSERT_TRUE(with[k].ok) << "breath " << k;
    EXPECT_NEAR(with[k].insp_ml, v.vt_ml, 1e-3 * v.vt_ml) << "breath " << k;
    EXPECT_NEAR(with[k].t_peak_s - with[k].t_start_s, v.it_s, 2e-3) << "breath " << k;
    if (without[k].ok) low = std::max(low, v.vt_ml - without[k].insp_ml);
  }
  EXPECT_GT(low, 0.005 * v.vt_ml);  // the corners rounded, unmodelled
}

// The same mixture at 30 fps, the second camera's share varying sample by
// sample, on a curve 2 L above its zero (an infant's 30 mL breaths, as
// `process` writes them): with the weights rounded to 4 decimals, as
// volume.csv carries them, their sums are off by up to 10⁻⁴, 0.2 mL on the
// sample. The fit takes them as a mean's weights, so the rounding costs
// nothing. Before, `analyse` of a spontaneous session's volume.csv gave
// IT 0.443 s where `process`, with the exact weights, gave 0.488 (truth 0.496).
TEST(BreathFit, RoundedTapWeightsAreAMeans) {
  sim::VentilatorSettings v;
  v.vt_ml = 30, v.rr_bpm = 40, v.it_s = 0.5, v.tau_s = 0.15;
  const auto c = sim::BreathingCurve::ventilator(v, 32, 0.37);
  const double fps = 30, dt = 1 / fps;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> phase(0.05, 0.95);
  const auto round4 = [](double w) { return std::round(w * 1e4) / 1e4; };
  std::vector<VolumeSample> rounded;
  double worst = 0;
  for (const VolumeSample& s : sample(c, 30, fps, 0, 1)) {
    const double share = 0.3 + 0.4 * phase(rng), f = phase(rng);  // camera 1's share
    const std::vector<SampleTap> taps = {
        {0.0f, static_cast<float>(share)},
        {static_cast<float>(-f * dt), static_cast<float>((1 - share) * (1 - f))},
        {static_cast<float>((1 - f) * dt), static_cast<float>((1 - share) * f)}};
    double v_mix = 0, sum = 0;
    std::vector<SampleTap> kept;
    for (const SampleTap& q : taps) {
      v_mix += q.weight * (2000 + c.volume_ml(s.t_s + q.dt_s));
      kept.push_back({q.dt_s, static_cast<float>(round4(q.weight))});
      sum += round4(q.weight);
    }
    worst = std::max(worst, std::abs(sum - 1));
    rounded.emplace_back(s.t_s, v_mix, kept);
  }
  ASSERT_GT(worst, 0.5e-4);  // the rounding is there
  auto g = guesses(c, 1, 29, fps, 7);
  for (BreathGuess& x : g)  // guesses() puts the curve at 1 L
    x.v_start += 1000, x.v_peak += 1000, x.v_end += 1000;
  BreathFitOptions o;
  o.flow = FlowProfile::Constant;
  const auto f = fit_breaths(rounded, g, 0.01, o);
  ASSERT_EQ(f.size(), g.size());
  for (size_t k = 0; k + 1 < g.size(); ++k) {
    ASSERT_TRUE(f[k].ok) << "breath " << k;
    EXPECT_NEAR(f[k].insp_ml, v.vt_ml, 2e-3 * v.vt_ml) << "breath " << k;
    EXPECT_NEAR(f[k].t_peak_s - f[k].t_start_s, v.it_s, 2e-3) << "breath " << k;
  }
}

// Sinusoidal (spontaneous) breaths in noise, SNR 15 at 30 fps: the run's flow
// shape is its own two parameters, which in noise trade against every
// breath's corners at once. The fit keeps the nested sinusoidal shape unless
// the free one fits better by more than those parameters' worth, so the run's
// IT stays unbiased: each seed's mean IT within 10 ms of the truth (60 s,
// 36–39 breaths a seed). With the free shape kept, 3 of these 8 seeds were
// 11–28 ms off, and the spontaneous preset end to end 34 and 49 ms short.
TEST(BreathFit, SpontaneousInNoiseKeepsItsShape) {
  sim::SpontaneousSettings s;  // 40 /min, 30 mL, IT 0.5 s
  for (unsigned seed = 1; seed <= 8; ++seed) {
    const auto c = sim::BreathingCurve::spontaneous(s, 62, seed);
    const double noise = s.vt_ml / 15;
    const FitErrors e = fit_errors(c, 30, noise, seed);
    ASSERT_GE(e.n, 10) << "seed " << seed;
    EXPECT_LT(std::abs(e.it), 0.01) << "seed " << seed;
  }
}

// A ventilator's end-inspiratory pause (0.3 s of a 1.0 s IT) at the paper's
// 7 fps in noise (SNR 10 per sample), 16 /min (each breath sampled at another
// phase): the pause shows in two samples a breath,
// and the whole run's breaths together show it. Held short by a narrow prior
// (SD 0.05 of IT), the plateau's corner was fitted as a rounded peak: Vt +8 %,
// IT +0.11 s (docs/breath.md).
TEST(BreathFit, PauseFoundInNoiseAtSevenFps) {
  sim::VentilatorSettings v;
  v.vt_ml = 400, v.rr_bpm = 16, v.it_s = 1.0, v.tau_s = 0.5, v.pause_s = 0.3;
  double vt_err = 0, it_err = 0;
  int runs = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const auto c = sim::BreathingCurve::ventilator(v, 62, 0.61 * seed);
    const FitErrors e = fit_errors(c, 7, v.vt_ml / 10, seed);
    ASSERT_GE(e.n, 10) << "seed " << seed;
    vt_err += e.vt, it_err += e.it, ++runs;
  }
  // Measured: +4.6 % and +0.053 s (with the prior's SD 0.05: +8.8 %, +0.103 s).
  // The rest is noise: on some runs a flow shape without a pause fits as well.
  EXPECT_LT(std::abs(vt_err / runs), 0.06);
  EXPECT_LT(std::abs(it_err / runs), 0.08);
}

// A volume-control breath with no pause (the demo's exp09: 100 mL, 30 /min,
// IT 0.9 s) at 30 fps in the demo's noise (SNR 50), its corners rounded over
// two frame intervals (each sample the mean of the model over the two frame
// intervals before it, as interpolation between frames and the cameras'
// mixture round them): no pause is taken, and Vt stays right. A plateau of a
// sample or two fitted the rounding, its level below the corner: Vt −1.8 %
// here, 3.5 % low on the demo (docs/breath.md, "Two sample gaps").
TEST(BreathFit, NoPauseFromARoundedCorner) {
  sim::VentilatorSettings v;
  v.vt_ml = 100, v.rr_bpm = 30, v.it_s = 0.9, v.tau_s = 0.4;
  const double fps = 30;
  BreathOptions o;
  o.fit.flow = FlowProfile::Constant;  // as the demo gives it
  double vt_err = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const auto c = sim::BreathingCurve::ventilator(v, 62, 0.37 * seed);
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0, v.vt_ml / 50);
    std::vector<VolumeSample> curve;
    for (double t = 0.013 * seed; t < 60; t += 1 / fps) {
      double y = 0;
      for (int k = 0; k < 9; ++k) y += c.volume_ml(t - k * 0.25 / fps) / 9;
      curve.push_back({t, 1000 + y + noise(rng)});
    }
    const BreathSummary r = analyse_breaths(curve, o);
    ASSERT_TRUE(r.vt_ml) << "seed " << seed;
    vt_err += *r.vt_ml / v.vt_ml - 1;
  }
  // Measured: −0.21 % (−1.80 % with a pause of one sample gap or more seen).
  EXPECT_LT(std::abs(vt_err / 6), 0.005);
}

// Every case of the in-noise tests below: 15 and 30 fps, SNR 10 and 20, seeds 1–2.
template <typename Check>
void for_each_noisy_case(Check&& check) {
  for (double fps : {15.0, 30.0})
    for (double snr : {10.0, 20.0})
      for (unsigned seed = 1; seed <= 2; ++seed)
        check(fps, snr, seed,
              std::to_string(fps) + " fps, SNR " + std::to_string(snr) + ", seed " +
                  std::to_string(seed));
}

// Passive spontaneous breaths in the same noise keep the passive fall.
void expect_passive_kept(const sim::SpontaneousSettings& passive, double fps, double snr,
                         unsigned seed, const std::string& what) {
  const FitErrors p = fit_errors(sim::BreathingCurve::spontaneous(passive, 62, seed), fps,
                                 passive.vt_ml / snr, seed);
  ASSERT_GE(p.n, 10) << what;
  EXPECT_EQ(p.cosine, 0) << what;
  EXPECT_EQ(p.braked, 0) << what;
}

// A sinusoidal phantom (500 mL, 15 /min, IT 1.6 s, no variation) in noise,
// SNR 10 and 20, at 15 and 30 fps: its breaths are fitted with the cosine
// fall, and their Vt and IT are unbiased. With only the passive expiration
// in the model: Vt +5 to +10 %, IT +0.25 to +0.5 s (docs/breath.md).
// Passive spontaneous breaths in the same noise keep the exponential.
TEST(BreathFit, CosineFallInNoise) {
  sim::SpontaneousSettings s;
  s.rr_bpm = 15, s.vt_ml = 500, s.it_s = 1.6;
  s.rr_cv = s.it_cv = s.vt_cv = 0;
  s.expiration = sim::Expiration::HalfCosine;
  sim::SpontaneousSettings passive = s;
  passive.expiration = sim::Expiration::Passive;
  passive.tau_s = 0.6;
  passive.rr_cv = 0.1, passive.it_cv = 0.08, passive.vt_cv = 0.12;
  for_each_noisy_case([&](double fps, double snr, unsigned seed, const std::string& what) {
    const FitErrors e =
        fit_errors(sim::BreathingCurve::spontaneous(s, 62, seed), fps, s.vt_ml / snr, seed);
    ASSERT_GE(e.n, 10) << what;
    EXPECT_EQ(e.cosine, e.n) << what;
    EXPECT_LT(std::abs(e.vt), 0.02) << what;
    // The smooth corners of a cosine place each breath's onset and peak
    // less tightly than a ventilator's: at 15 fps, SNR 10, runs' mean IT
    // came out −0.040, +0.040 and −0.044 s, seeds 1–3 (at 30 fps, SNR 10: within
    // 0.007 s; SNR 20: 0.022 s at 15 fps, 0.002 s at 30).
    EXPECT_LT(std::abs(e.it), fps < 20 && snr < 15 ? 0.06 : 0.03) << what;
    expect_passive_kept(passive, fps, snr, seed, what);
  });
}

// Braked spontaneous breaths (500 mL, 15 /min, IT 1.6 s, τ 0.4 s, released
// over 0.6 s: the expiratory flow peaks 0.6 s in) in noise, SNR 10 and 20, at
// 15 and 30 fps, with the simulator's spontaneous variation: fitted braked,
// the release time found within 0.02 s, a run's mean Vt within 0.6 % and IT
// within 0.03 s (30 fps) and 0.07 s (15 fps, SNR 10: no sign in common).
// With the passive fall alone (the braking switched off, these same draws)
// the fit bends each peak into the rounded top: Vt −0.9…−2.5 %, IT
// +0.02…+0.08 s. Passive breaths in the same noise are not braked.
TEST(BreathFit, BrakedFallInNoise) {
  sim::SpontaneousSettings s;
  s.rr_bpm = 15, s.vt_ml = 500, s.it_s = 1.6, s.tau_s = 0.4, s.brake_s = 0.6;
  s.rr_cv = 0.03, s.it_cv = 0.03, s.vt_cv = 0.05;
  sim::SpontaneousSettings passive = s;
  passive.brake_s = 0;
  for_each_noisy_case([&](double fps, double snr, unsigned seed, const std::string& what) {
    const FitErrors e =
        fit_errors(sim::BreathingCurve::spontaneous(s, 62, seed), fps, s.vt_ml / snr, seed);
    ASSERT_GE(e.n, 10) << what;
    EXPECT_EQ(e.braked, e.n) << what;
    EXPECT_NEAR(e.brake_s, s.brake_s, 0.05) << what;
    EXPECT_LT(std::abs(e.vt), 0.01) << what;
    EXPECT_LT(std::abs(e.it), fps < 20 && snr < 15 ? 0.08 : 0.04) << what;
    expect_passive_kept(passive, fps, snr, seed, what);
  });
}

// Vuong's z against its closed form: per-sample log-likelihood ratios
// d = ½(a² − b²) of 0.5, 1.5, 2.5 and 3.5 (mean 2, SD √1.25) give
// 4 · 2 / (√4 · √1.25) = 3.578; the models swapped, its negative; equal
// fits, 0; every sample equally better, beyond doubt.
TEST(Vuong, ClosedForm) {
  const std::vector<double> a{1, std::sqrt(3.0), std::sqrt(5.0), std::sqrt(7.0)}, b(4, 0.0);
  EXPECT_NEAR(detail::vuong_z(a, b), 8 / (2 * std::sqrt(1.25)), 1e-12);
  EXPECT_NEAR(detail::vuong_z(b, a), -8 / (2 * std::sqrt(1.25)), 1e-12);
  EXPECT_EQ(detail::vuong_z(a, a), 0);
  EXPECT_EQ(detail::vuong_z(std::vector<double>(5, 1.0), std::vector<double>(5, 0.0)), HUGE_VAL);
  // b's extra parameters worth 2 taken off the ratio's sum of 8.
  EXPECT_NEAR(detail::vuong_z(a, b, 2), 6 / (2 * std::sqrt(1.25)), 1e-12);
  // Every sample equally better by 0.5 (sum 2.5), less 3: beyond doubt, the other way.
  EXPECT_EQ(detail::vuong_z(std::vector<double>(5, 1.0), std::vector<double>(5, 0.0), 3),
            -HUGE_VAL);
}

// The other kind of inspiratory flow is fitted beside the kept one, and the
// analysis says when the curve does not settle which (docs/breath.md, "The
// inspiratory shape in noise"). A clean ventilator curve settles it: the
// sinusoidal fit holds no evidence. Spontaneous infant breaths at SNR 3 and
// 15 fps do not: the two shapes' Vt differ by several % (+11.75 % and
// +7.5 % on the bench's draws), and the evidence is shared.
TEST(BreathFit, SaysWhenTheCurveDoesNotSettleTheFlow) {
  const auto vc = test::ventilator(500, 20, 0.9, 0.4, 0.37, 32);
  const auto f = fit_breaths(sample(vc, 30, 30, 0, 1), guesses(vc, 1, 29, 30, 7), 0.01);
  ASSERT_GE(f.size(), 6u);
  for (const auto& x : f) {
    ASSERT_TRUE(x.ok);
    EXPECT_TRUE(std::isfinite(x.other_flow_vt_ml));
    EXPECT_TRUE(x.other_flow_sinusoidal);
    EXPECT_LT(x.other_flow_weight, 1e-6);
  }
  EXPECT_FALSE(detail::unsettled_flow_warning(f));

  int said = 0, reported = 0;
  for (unsigned seed = 0; seed < 8; ++seed) {
    const auto c = sim::BreathingCurve::spontaneous(sim::SpontaneousSettings{}, 60, 100 + seed);
    const auto curve = sample(c, 60, 15, 10.0, 31 + seed);  // 30 mL breaths: SNR 3
    double truth = 0;
    int n = 0;
    for (const auto& b : c.breaths())
      if (b.t_start_s > 0.5 && b.t_end_s() < 59.5) truth += b.vt_ml, ++n;
    truth /= n;
    BreathOptions o;
    const BreathSummary with = analyse_breaths(curve, o);
    o.fit.compare_flow_shapes = false;
    const BreathSummary without = analyse_breaths(curve, o);
    // The comparison changes no figure: the kept fit is the same.
    EXPECT_EQ(with.vt_ml, without.vt_ml) << "seed " << seed;
    EXPECT_EQ(with.it_s, without.it_s) << "seed " << seed;
    const bool warned = with.flow_unsettled;
    // The flag and its warning go together.
    EXPECT_EQ(warned, std::any_of(with.warnings.begin(), with.warnings.end(),
                                  [](const auto& w) {
                                    return w.find("which the curve does not settle") !=
                                           std::string::npos;
                                  }))
        << "seed " << seed;
    EXPECT_FALSE(without.flow_unsettled) << "seed " << seed;
    for (const auto& w : without.warnings)
      EXPECT_EQ(w.find("does not settle"), std::string::npos) << "seed " << seed;
    if (!with.vt_ml) continue;
    ++reported, said += warned;
    std::printf("seed %u: Vt %.2f for %.2f mL, warned %d\n", seed, *with.vt_ml, truth, int(warned));
    // A Vt this far off is said to depend on the flow.
    if (std::abs(*with.vt_ml / truth - 1) > 0.1) EXPECT_TRUE(warned) << "seed " << seed;
  }
  ASSERT_GE(reported, 4);
  EXPECT_GE(said, 2);
}

// The fit's own bias in noise is measured on the fitted model and taken off
// (a parametric bootstrap, docs/breath.md, "The fit's bias taken off").
// Volume control, 500 mL at 20 /min, 30 fps, SNR 3 a sample, the flow given:
// the same fits without the correction are high by a few percent, with it
// within a percent (measured: +2.94 % as fitted, +0.49 % corrected; +1.12 %
// when the draws were solved from the fit rather than from their own
// search's start). A noise-free curve is left as fitted.
TEST(BreathFit, TakesItsOwnBiasInNoiseOff) {
  const auto clean = test::ventilator(500, 20, 0.9, 0.4, 0.37, 32);
  BreathFitOptions o;
  o.flow = FlowProfile::Constant;
  BreathFitOptions off = o;
  off.bias_draws = 0;
  {
    const auto curve = sample(clean, 30, 30, 0, 1);
    const auto g = guesses(clean, 1, 29, 30, 7);
    const auto a = fit_breaths(curve, g, 0.01, o), b = fit_breaths(curve, g, 0.01, off);
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k) {
      EXPECT_NEAR(a[k].insp_ml, b[k].insp_ml, 1e-4 * b[k].insp_ml) << "breath " << k;
      EXPECT_NEAR(a[k].t_peak_s, b[k].t_peak_s, 1e-4) << "breath " << k;
    }
  }
  double with = 0, without = 0;
  int n = 0;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    const auto c = test::ventilator(500, 20, 0.9, 0.4, 0.23 * seed);
    const auto curve = sample(c, 60, 30, 500.0 / 3, seed);
    const auto g = guesses(c, 1, 59, 30, seed);
    const auto a = fit_breaths(curve, g, 500.0 / 3, o), b = fit_breaths(curve, g, 500.0 / 3, off);
    for (size_t k = 0; k < a.size(); ++k) {
      if (!a[k].ok || !b[k].ok) continue;
      with += 0.5 * (a[k].insp_ml + a[k].exp_ml) / 500 - 1;
      without += 0.5 * (b[k].insp_ml + b[k].exp_ml) / 500 - 1;
      ++n;
    }
  }
  ASSERT_GE(n, 100);
  std::printf("mean Vt error: %+.2f %% corrected, %+.2f %% as fitted (%d breaths)\n",
              100 * with / n, 100 * without / n, n);
  EXPECT_GT(without / n, 0.015);
  EXPECT_LT(std::abs(with / n), 0.01);
}

// Off, nothing is fitted.
TEST(BreathFit, Off) {
  sim::VentilatorSettings v;
  const auto c = sim::BreathingCurve::ventilator(v, 32, 0.37);
  BreathFitOptions o;
  o.enabled = false;
  const auto f = fit_breaths(sample(c, 30, 30, 0, 1), guesses(c, 1, 29, 30, 7), 0.01, o);
  ASSERT_FALSE(f.empty());
  for (const auto& x : f) EXPECT_FALSE(x.ok);
}

}  // namespace
}  // namespace breathcam
