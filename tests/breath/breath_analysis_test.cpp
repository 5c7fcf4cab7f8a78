#include "breath/breath_analysis.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "curves.h"
#include "io/error.h"
#include "sim/breathing.h"

namespace breathcam {
namespace {

using test::sample;
using test::ventilator;

// The true figures of the breaths whose peaks lie in [a, b].
struct Truth {
  double vt, it, rr;
  size_t n;
};
Truth truth(const sim::BreathingCurve& c, double a, double b) {
  Truth t{0, 0, 0, 0};
  double first = 0, last = 0;
  for (const auto& br : c.breaths()) {
    if (br.t_start_s < a || br.t_end_s() > b) continue;
    if (t.n == 0) first = br.t_peak_s();
    last = br.t_peak_s();
    t.vt += br.vt_ml;
    t.it += br.ti_s;
    ++t.n;
  }
  t.vt /= t.n;
  t.it /= t.n;
  t.rr = 60 * (t.n - 1) / (last - first);
  return t;
}

struct Case {
  double vt, rr, it, tau, fps, noise;
};

void report(const char* name, const Case& k, const BreathSummary& s, const Truth& t) {
  std::printf(
      "%s vt %g rr %g fps %g noise %g: breaths %zu/%zu  Vt %+.3f mL  RR %+.3f  IT %+.4f s\n", name,
      k.vt, k.rr, k.fps, k.noise, s.breaths.size(), t.n, s.vt_ml.value_or(NAN) - t.vt,
      s.rr_bpm.value_or(NAN) - t.rr, s.it_s.value_or(NAN) - t.it);
}

TEST(BreathAnalysis, VentilatorCurvesNoiseFree) {
  // Pediatric breaths at 7 fps (Vt −3.6 %, IT +0.10 s) miss these bounds: docs/breath.md.
  for (const Case& k : {Case{500, 20, 0.9, 0.4, 30, 0}, Case{10, 50, 0.5, 0.15, 30, 0},
                        Case{500, 20, 0.9, 0.4, 7, 0}}) {
    const auto c = ventilator(k.vt, k.rr, k.it, k.tau, 0.37);
    const BreathSummary s = analyse_breaths(sample(c, 60, k.fps, k.noise, 1));
    const Truth t = truth(c, 0.013, 60.0);
    report("clean", k, s, t);
    ASSERT_TRUE(s.vt_ml && s.rr_bpm && s.it_s);
    EXPECT_NEAR(*s.vt_ml, t.vt, (k.fps >= 30 ? 0.005 : 0.02) * t.vt);
    EXPECT_NEAR(*s.rr_bpm, t.rr, 0.05);
    EXPECT_NEAR(*s.it_s, t.it, k.fps >= 30 ? 0.005 : 0.04);
  }
}

// Noise of the volume pipeline (about 2.2 mL rms a sample): every breath is
// found, the rate is right, and the fits' noise bias stays small. Picking the
// most extreme noisy sample (the estimator before the fixed windows) gave
// +3.8 mL on 10 mL breaths and IT 0.07–0.24 s long. On the 10 mL breath
// (4.5 σ) the local fits gave Vt +0.32…+0.71 mL, IT −0.016…+0.004 s; the
// whole-breath fit gives Vt +0.07…+0.75 mL, IT −0.036…−0.006 s.
TEST(BreathAnalysis, VentilatorCurvesWithNoiseFindEveryBreath) {
  struct Bound {
    Case k;
    double vt_tol;
  };
  for (unsigned seed : {1u, 2u, 3u})
    for (const Bound& b :
         {Bound{{500, 20, 0.9, 0.4, 30, 2.2}, 1.5}, Bound{{50, 40, 0.5, 0.15, 30, 2.2}, 2.5},
          Bound{{10, 50, 0.5, 0.15, 30, 2.2}, 1.5}}) {
      const Case& k = b.k;
      const auto c = ventilator(k.vt, k.rr, k.it, k.tau, 0.1 * seed);
      const BreathSummary s = analyse_breaths(sample(c, 60, k.fps, k.noise, seed));
      const Truth t = truth(c, 0.013, 60.0);
      report("noisy", k, s, t);
      ASSERT_TRUE(s.vt_ml && s.rr_bpm && s.it_s);
      EXPECT_NEAR(static_cast<double>(s.breaths.size()), static_cast<double>(t.n), 1.0);
      EXPECT_NEAR(*s.rr_bpm, t.rr, 0.2);
      EXPECT_NEAR(*s.vt_ml, t.vt, b.vt_tol);
      EXPECT_NEAR(*s.it_s, t.it, 0.04);
      EXPECT_NEAR(s.noise_ml, 2.2, 0.4);  // the noise estimate itself
    }
}

// Cameras stamp frames with jitter. Interpolating onto a uniform grid before
// fitting cut the corners by 0.5 % of Vt; the fits use the recorded samples.
// A sinusoidal volume curve (a phantom driven by a crank, a belt): rounded
// troughs and peaks, which the local fits must find at their vertices. Its
// expiration is no exponential, so the whole-breath fit is not what this
// checks (docs/breath.md, "A limit found on 2026-12-20").
TEST(BreathAnalysis, SinusoidalCurveGivesItsAmplitudeAndHalfPeriods) {
  for (double period : {2.0, 3.0, 5.0}) {
    std::vector<VolumeSample> c;
    for (int i = 0; i < 1800; ++i) {
      const double t = i / 30.0;
      c.push_back({t, 1000 + 250 * (1 - std::cos(2 * M_PI * t / period))});
    }
    BreathOptions o;
    o.fit.enabled = false;
    const BreathSummary r = analyse_breaths(c, o);
    ASSERT_TRUE(r.vt_ml && r.it_s && r.rr_bpm) << period;
    EXPECT_NEAR(*r.vt_ml, 500, 5) << period;  // was 416–423 with every trough late
    EXPECT_NEAR(*r.it_s, period / 2, 0.02 * period) << period;
    EXPECT_NEAR(*r.rr_bpm, 60 / period, 0.01) << period;
  }
}

// The same phantom in noise (σ 10 mL on 500 mL), with the whole-breath fit:
// its expiration, a half cosine whose flow starts at zero, is held by the
// model's cosine fall, so Vt and IT stay near right. With the passive
// (exponential) expiration alone the fit put every peak where the fall is
// already steep: Vt +5 to +10 %, IT +0.25 to +0.45 s (docs/breath.md).
TEST(BreathAnalysis, SinusoidalCurveInNoiseWithTheBreathFit) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, 10);
  struct Case {
    double period, share, fps;  // share: the inspiration's share of the period
  };
  for (const Case& k : {Case{3, 0.4, 15}, Case{3, 0.5, 30}, Case{5, 0.4, 30}, Case{5, 0.5, 15}}) {
    std::vector<VolumeSample> c;
    for (double t = 0.013; t < 60; t += 1 / k.fps) {
      const double x = std::fmod(t, k.period) / k.period;
      const double v = x < k.share ? 1 - std::cos(M_PI * x / k.share)
                                   : 1 + std::cos(M_PI * (x - k.share) / (1 - k.share));
      c.push_back({t, 1000 + 250 * v + noise(rng)});
    }
    const BreathSummary r = analyse_breaths(c);
    const std::string what = "period " + std::to_string(k.period) + ", share " +
                             std::to_string(k.share) + ", " + std::to_string(k.fps) + " fps";
    ASSERT_TRUE(r.vt_ml && r.it_s) << what;
    // Measured: within 0.3 % and 0.02 s but for period 3, share 0.5, 30 fps:
    // 492.9 mL, IT 1.457 s, all from the first breath, whose trough the
    // local fits placed 0.56 s late on the flat bottom (417 mL, IT 0.88 s).
    EXPECT_NEAR(*r.vt_ml, 500, 7.5) << what;
    EXPECT_NEAR(*r.it_s, k.share * k.period, 0.05) << what;
  }
}

// A fall the model's families do not hold: the expiratory flow rising from
// zero and peaking τ in, as through two equal compartments in series (left
// share (1 + x)·e^(−x), x = e/τ, rescaled to reach the baseline at the
// breath's end), after a sinusoidal inspiration; σ 10 mL on 500 mL. The
// braked passive fall comes nearest it.
TEST(BreathAnalysis, ExpirationWhoseFlowPeaksLateInNoise) {
  std::mt19937 rng(12);
  std::normal_distribution<double> noise(0, 10);
  struct Case {
    double period, fps;
  };
  for (const Case& k : {Case{3, 15}, Case{3, 30}, Case{5, 15}, Case{5, 30}}) {
    const double ti = 0.4 * k.period, te = k.period - ti, tau = te / 6;
    const auto left = [&](double e) { return (1 + e / tau) * std::exp(-e / tau); };
    std::vector<VolumeSample> c;
    for (double t = 0.013; t < 60; t += 1 / k.fps) {
      const double s = std::fmod(t, k.period);
      const double v =
          s < ti ? (1 - std::cos(M_PI * s / ti)) / 2 : (left(s - ti) - left(te)) / (1 - left(te));
      c.push_back({t, 1000 + 500 * v + noise(rng)});
    }
    const BreathSummary r = analyse_breaths(c);
    const std::string what =
        "period " + std::to_string(k.period) + ", " + std::to_string(k.fps) + " fps";
    ASSERT_TRUE(r.vt_ml && r.it_s) << what;
    // Measured: Vt 496.5–499.2 mL, IT 0.012–0.041 s short; with the passive
    // fall alone 487.3–527.4 mL, IT +0.03…+0.25 s.
    EXPECT_NEAR(*r.vt_ml, 500, 6) << what;
    EXPECT_NEAR(*r.it_s, ti, 0.05) << what;
  }
}

TEST(BreathAnalysis, JitteredTimestampsKeepVtAndIt) {
  const auto c = ventilator(500, 20, 0.9, 0.4, 0.37);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.003, 0.003);
  std::vector<VolumeSample> curve;
  for (int i = 0; i < 1800; ++i) {
    const double t = 0.013 + i / 30.0 + jitter(rng);
    curve.push_back({t, 1000 + c.volume_ml(t)});
  }
  const BreathSummary s = analyse_breaths(curve);
  const Truth t = truth(c, 0.013, 60.0);
  ASSERT_TRUE(s.vt_ml && s.it_s);
  EXPECT_NEAR(*s.vt_ml, t.vt, 0.002 * t.vt);
  EXPECT_NEAR(*s.it_s, t.it, 0.01);
}

// A recording that stops mid-expiration: that last breath has no end yet and
// is left out, rather than reported with a short expired volume.
TEST(BreathAnalysis, RecordingEndingMidExpirationDropsTheCutBreath) {
  const auto c = ventilator(500, 20, 0.9, 0.4, 0.0);  // breaths start at 0, 3, 6 … s
  const BreathSummary s = analyse_breaths(sample(c, 58.5, 30, 0, 1));
  ASSERT_FALSE(s.breaths.empty());
  for (const auto& b : s.breaths) {
    EXPECT_NEAR(b.exp_ml, 500, 5) << "breath peaking at " << b.t_peak_s << " s";
    EXPECT_NEAR(b.insp_ml, 500, 5) << "breath peaking at " << b.t_peak_s << " s";
  }
  EXPECT_LT(s.breaths.back().t_peak_s, 55);
}

TEST(BreathAnalysis, SlowDriftDoesNotChangeVt) {
  const auto c = ventilator(500, 20, 0.9, 0.4, 0.37);
  const BreathSummary flat = analyse_breaths(sample(c, 60, 30, 0, 1));
  const BreathSummary drift = analyse_breaths(sample(c, 60, 30, 0, 1, 0.013, 2.0));  // 2 mL/s
  ASSERT_TRUE(flat.vt_ml && drift.vt_ml);
  // Inspired and expired volumes shift by ± drift × time; their mean stays within 0.5 %.
  EXPECT_NEAR(*drift.vt_ml, *flat.vt_ml, 0.005 * *flat.vt_ml);
  EXPECT_NEAR(*drift.rr_bpm, *flat.rr_bpm, 0.01);
}

// A movement (a raised cosine of 1.5 s and 4 Vt on a slow drift, as the
// sweep's) over fast infant breaths: the spectrum gates it out, the analysis
// names it, counts no breath inside it and no interval across it. (In the
// sweep the movement sometimes merged with a breath into one under 3 × the
// median Vt, and the interval twice the period around it gave 48.9 /min for
// 50; these six placements the earlier code also got right, but unnamed.)
TEST(BreathAnalysis, AMovementIsNamedAndItsBreathsNotCounted) {
  const auto c = ventilator(10, 50, 0.5, 0.15, 0.37);
  for (int m = 0; m < 6; ++m) {
    const double centre = 25 + 0.53 * m, half = 0.75;  // the movement: centre ± half
    std::vector<VolumeSample> v = sample(c, 60, 30, 1.0, 40 + m);
    for (VolumeSample& x : v) {
      x.volume_ml += 5 * std::sin(2 * M_PI * x.t_s / 30);
      if (std::abs(x.t_s - centre) < half)
        x.volume_ml += 40 * 0.5 * (1 + std::cos(M_PI * (x.t_s - centre) / half));
    }
    const BreathSummary s = analyse_breaths(v);
    ASSERT_TRUE(s.rr_bpm) << "movement at " << centre;
    EXPECT_NEAR(*s.rr_bpm, 50, 0.2) << "movement at " << centre;
    ASSERT_EQ(s.spectral.transients.size(), 1u) << "movement at " << centre;
    const Transient& g = s.spectral.transients[0];
    EXPECT_LE(g.start_s, centre - half + 0.1);
    EXPECT_GE(g.end_s, centre + half - 0.1);
    for (const BreathEvent& b : s.breaths)  // (the gated span pads the movement by 1 s)
      EXPECT_FALSE(std::abs(b.t_peak_s - centre) < half)
          << "a breath counted at " << b.t_peak_s << " s";
    int named = 0;
    for (const std::string& w : s.warnings) named += w.rfind("movement at t = ", 0) == 0;
    EXPECT_EQ(named, 1) << "movement at " << centre;
  }
}

// A recording that ends shortly after a peak: the rise to that peak, too
// near the end to be confirmed as an extremum, shows that the breath before
// it ended at its trough. That breath counts (the earlier code dropped it as
// "still falling at the end", which the fall after the unconfirmed peak is,
// when the last peak lay 0.25–0.30 s before the last sample), and with it the
// breaths cover the curve, so the rhythm confirms them (quality 1, not 0.5:
// the demo's exp04 at 30 fps had quality 0.50 from this alone).
TEST(BreathAnalysis, ABreathEndedByARiseAtTheRecordingsEndCounts) {
  for (double d : {0.15, 0.25, 0.3, 0.4}) {  // the last peak, seconds before the last sample
    const double last_peak = 59.98 - d, phase = std::fmod(0.9 - last_peak + 300, 3.0);
    const auto c = ventilator(350, 20, 0.9, 0.4, phase);
    const Truth t = truth(c, 0.013, 60.0);
    double last_end = 0;
    for (const auto& b : c.breaths())
      if (b.t_end_s() <= 60) last_end = b.t_end_s();
    for (double noise : {0.0, 2.4}) {
      const BreathSummary s = analyse_breaths(sample(c, 60, 30, noise, 3));
      ASSERT_EQ(s.breaths.size(), t.n) << "last peak " << d << " s before the end, noise " << noise;
      EXPECT_NEAR(s.breaths.back().t_end_s, last_end, 0.03) << d << " s, noise " << noise;
      EXPECT_NEAR(s.breaths.back().vt_ml, 350, 3) << d << " s, noise " << noise;
      EXPECT_GT(s.quality, 0.9) << d << " s, noise " << noise;
    }
  }
}

TEST(BreathAnalysis, SpontaneousBreathingWithAPause) {
  sim::SpontaneousSettings sp;
  sp.apneas = {{20, 12}};
  const auto c = sim::BreathingCurve::spontaneous(sp, 60, 7);
  const BreathSummary s = analyse_breaths(sample(c, 60, 30, 0, 1));
  const Truth t = truth(c, 0.013, 60.0);
  report("spont", Case{sp.vt_ml, sp.rr_bpm, sp.it_s, sp.tau_s, 30, 0}, s, t);
  EXPECT_NEAR(static_cast<double>(s.breaths.size()), static_cast<double>(t.n), 1.0);
  ASSERT_TRUE(s.vt_ml);
  EXPECT_NEAR(*s.vt_ml, t.vt, 0.02 * t.vt);
  bool pause = false;
  for (const auto& w : s.warnings) pause = pause || w.find("pause") != std::string::npos;
  EXPECT_TRUE(pause);
}

TEST(BreathAnalysis, FlatCurveAndSingleBreathGiveNulls) {
  std::vector<VolumeSample> flat;
  for (int i = 0; i < 600; ++i) flat.push_back({i / 30.0, 1000.0});
  const BreathSummary f = analyse_breaths(flat);
  EXPECT_TRUE(f.breaths.empty());
  EXPECT_FALSE(f.vt_ml || f.rr_bpm || f.it_s);
  ASSERT_FALSE(f.warnings.empty());
  EXPECT_NE(f.warnings[0].find("no breath"), std::string::npos);

  sim::Breath b;
  b.t_start_s = 2;
  b.ti_s = 0.9;
  b.te_s = 2;
  b.vt_ml = 300;
  const sim::BreathingCurve one({b});
  const BreathSummary o = analyse_breaths(sample(one, 8, 30, 0, 1));
  ASSERT_EQ(o.breaths.size(), 1u);
  EXPECT_TRUE(o.vt_ml);
  EXPECT_FALSE(o.rr_bpm);
  EXPECT_FALSE(o.warnings.empty());

  EXPECT_FALSE(analyse_breaths({{0, 1}, {1, 2}}).warnings.empty());  // too few samples
}

TEST(BreathAnalysis, SamplesOutOfOrderAreAnError) {
  std::vector<VolumeSample> c;
  for (int i = 0; i < 100; ++i) c.push_back({i / 30.0, 0});
  std::swap(c[40], c[41]);
  EXPECT_THROW(analyse_breaths(c), Error);
}

}  // namespace
}  // namespace breathcam
