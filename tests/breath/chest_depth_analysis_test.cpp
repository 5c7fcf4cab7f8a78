// The breath analysis on D435-like chest-depth curves (sim/chest_depth.h):
// adults breathing paced at 10 and 15 /min, 65 s at 15 fps, seen from 1, 2 and
// 3 m, where the per-sample noise of the chest's mean depth is about the breath
// itself (SNR ≈ 1.5 at 2 m, ≈ 0.65 at 3 m). Goal: RR within 1 /min of the true
// rate, and never off by a factor of 1.5 or more. Where the curve's SNR is
// below 1 (3 m here) the rule is "null rather than wrong": a rate,
// when given, must meet the goal, but none may be given.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "breath/breath_analysis.h"
#include "sim/chest_depth.h"

namespace breathcam {
namespace {

// Every case is printed (RR found against the truth); the goal is asserted for each.
void check_distance(double distance_m) {
  int failed = 0;
  for (int ri = 0; ri < 2; ++ri) {
    const double rr = ri == 0 ? 10 : 15;
    for (int k = 1; k <= 3; ++k) {
      sim::ChestDepthOptions o;
      o.distance_m = distance_m;
      o.rr_bpm = rr;
      // A fresh noise draw for every case (the noise depends on the seed only).
      o.seed = static_cast<uint64_t>(100 * distance_m + 10 * ri + k);
      const sim::ChestDepthCurve r = sim::chest_depth_curve(o);
      const double truth = r.true_rate_bpm();
      const BreathSummary s = analyse_breaths(r.curve);
      std::string warnings;
      for (const auto& w : s.warnings) warnings += (warnings.empty() ? "" : "; ") + w;
      const bool ok = s.rr_bpm && std::abs(*s.rr_bpm - truth) <= 1.0 &&
                      std::max(*s.rr_bpm / truth, truth / *s.rr_bpm) < 1.5;
      failed += !ok;
      std::printf(
          "%.0f m, %2.0f /min, seed %3d: SNR %.2f (A %.2f mm, σ %.2f mm) | true %.3f "
          "| RR %s (%+.3f) source %s, quality %.2f, %zu breaths%s%s\n",
          distance_m, rr, static_cast<int>(o.seed), r.snr(), r.amplitude_mm, r.noise_sd_mm, truth,
          s.rr_bpm ? std::to_string(*s.rr_bpm).substr(0, 6).c_str() : "none",
          s.rr_bpm ? *s.rr_bpm - truth : NAN, s.rr_source.empty() ? "-" : s.rr_source.c_str(),
          s.quality, s.breaths.size(), ok ? "" : "  <-- MISSES THE GOAL",
          warnings.empty() ? "" : (" | " + warnings).c_str());
      ASSERT_GT(truth, 0);
      if (r.snr() >= 1) {
        EXPECT_TRUE(s.rr_bpm.has_value()) << distance_m << " m, " << rr << " /min, seed " << o.seed;
      }
      if (!s.rr_bpm) continue;
      EXPECT_NEAR(*s.rr_bpm, truth, 1.0) << distance_m << " m, " << rr << " /min, seed " << o.seed;
      EXPECT_LT(std::max(*s.rr_bpm / truth, truth / *s.rr_bpm), 1.5)
          << distance_m << " m, " << rr << " /min, seed " << o.seed;
    }
  }
  std::printf("%.0f m: %d of 6 cases miss the goal\n", distance_m, failed);
}

// Seed 101 (10 /min) once gave 11.02 against 9.85: breaths split where the
// posture drift bends the curve, clear (13 σ) but unlike the rhythm's count;
// such breaths now give way to the robust rhythm (max_count_mismatch).
TEST(ChestDepthAnalysis, RateAtOneMetre) {
  check_distance(1.0);
}
TEST(ChestDepthAnalysis, RateAtTwoMetres) {
  check_distance(2.0);
}
// SNR 0.61–0.66 a sample: 15 /min, seeds 311–313 give no RR (breaths at
// 2.9–3.6 σ of the smoothed noise, the rhythm not significant): null, not
// wrong, but a miss against the held-out recordings' goal (docs/breath.md).
// The 10 /min cases are within 0.31 /min.
TEST(ChestDepthAnalysis, RateAtThreeMetres) {
  check_distance(3.0);
}

// Below one σ a sample the detection misses breaths that the whole curve's
// spectrum still shows beyond doubt (false-alarm chance ≤ 10⁻⁶, no
// fundamental below it): the rate then comes from the spectrum alone, where
// requiring the breath count's confirmation gives nothing. 3 m, 10 /min, ten
// noise draws not used elsewhere; every rate given is right.
TEST(ChestDepthAnalysis, ARhythmBeyondDoubtGivesTheRateAlone) {
  int with = 0, without = 0, spectrum = 0;
  for (uint64_t seed = 6000; seed < 6010; ++seed) {
    sim::ChestDepthOptions o;
    o.distance_m = 3;
    o.rr_bpm = 10;
    o.seed = seed;
    const sim::ChestDepthCurve r = sim::chest_depth_curve(o);
    const double truth = r.true_rate_bpm();
    BreathOptions strict;
    strict.spectrum_alone_false_alarm = 0;  // the breath count must confirm
    strict.spectrum_alone_coloured_false_alarm = 0;
    const BreathSummary a = analyse_breaths(r.curve), b = analyse_breaths(r.curve, strict);
    for (const BreathSummary* s : {&a, &b}) {
      if (s->rr_bpm) {
        EXPECT_NEAR(*s->rr_bpm, truth, 1.0) << "seed " << seed;
      }
    }
    with += a.rr_bpm.has_value();
    without += b.rr_bpm.has_value();
    spectrum += a.rr_source == "spectrum";
  }
  std::printf("3 m, 10 /min: %d of 10 rates (%d from the spectrum), %d with the count required\n",
              with, spectrum, without);
  EXPECT_GT(with, without);
}

// Posture drift puts power at the band's low end, near half the breathing
// rate. These two 2 m, 10 /min curves once gave 5.3 and 4.9 /min: the drift's
// bump was taken for the fundamental of which the true rate was a harmonic.
// A sub-harmonic must now stand out of the drift's fitted background itself
// (or show harmonics that the rate cannot explain).
TEST(ChestDepthAnalysis, PostureDriftIsNotTakenForTheFundamental) {
  for (uint64_t seed : {9101u, 9161u}) {
    sim::ChestDepthOptions o;
    o.distance_m = 2;
    o.rr_bpm = 10;
    o.seed = seed;
    const sim::ChestDepthCurve r = sim::chest_depth_curve(o);
    const BreathSummary s = analyse_breaths(r.curve);
    ASSERT_TRUE(s.spectral.rate_bpm.has_value()) << "seed " << seed;
    EXPECT_NEAR(*s.spectral.rate_bpm, r.true_rate_bpm(), 1.0) << "seed " << seed;
    if (s.rr_bpm) {
      EXPECT_NEAR(*s.rr_bpm, r.true_rate_bpm(), 1.0) << "seed " << seed;
    }
  }
}

// No breathing at all at 1 m: the posture drift (1.5 mm, five times the
// camera's noise there) wobbles at 4–8 /min far above the white floor. Such
// a rhythm does not stand out of the curve's fitted noise background, so it
// never gives a rate from the spectrum alone, and "breaths" that agree with
// it come with a low quality and a warning (they once gave rates of quality
// up to 0.98 on 79 of 80 such curves: docs/breath.md, "Drift alone").
TEST(ChestDepthAnalysis, DriftAloneIsNoConfidentRate) {
  int given = 0;
  for (uint64_t seed = 6100; seed < 6110; ++seed) {
    sim::ChestDepthOptions o;
    o.distance_m = 1;
    o.vt_ml = 1e-3;  // the noise and drift of a breathing curve, no breath
    o.seed = seed;
    const BreathSummary s = analyse_breaths(sim::chest_depth_curve(o).curve);
    EXPECT_LT(s.quality, 0.5) << "seed " << seed;
    if (!s.rr_bpm) continue;
    ++given;
    EXPECT_EQ(s.rr_source, "breaths") << "seed " << seed;
    bool warned = false;
    for (const auto& w : s.warnings)
      warned = warned || w.find("drift or sway") != std::string::npos;
    EXPECT_TRUE(warned) << "seed " << seed;
  }
  std::printf("1 m, no breathing: %d of 10 rates, all of low quality\n", given);
}

}  // namespace
}  // namespace breathcam
