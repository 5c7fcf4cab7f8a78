#include "breath/regional_breaths.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "io/error.h"
#include "sim/breathing.h"

namespace breathcam {
namespace {

struct Regional {
  std::vector<VolumeSample> whole;
  RegionalCurves regions;
};

// The thorax carries a·V(t), the abdomen b·V(t − lag) (V: an infant's
// spontaneous breathing, 40 /min), the right side `right` of the whole;
// each region gets its own white noise of σ (the whole is their sum, so its
// noise is √2 σ).
Regional make(double a, double b, double lag_s, double right, double fps, double sigma,
              unsigned seed) {
  sim::SpontaneousSettings s;
  const auto c = sim::BreathingCurve::spontaneous(s, 64, seed);
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, sigma);
  Regional r;
  for (double t = 1.0; t < 61; t += 1 / fps) {
    const double th = 500 + a * c.volume_ml(t) + (sigma > 0 ? g(rng) : 0);
    const double ab = 500 + b * c.volume_ml(t - lag_s) + (sigma > 0 ? g(rng) : 0);
    r.whole.push_back({t, th + ab});
    r.regions.thorax_ml.push_back(th);
    r.regions.abdomen_ml.push_back(ab);
    r.regions.right_ml.push_back(right * (th + ab));
    r.regions.left_ml.push_back((1 - right) * (th + ab));
  }
  return r;
}

// Synchronous: the thorax's share is a / (a + b), the angle about 0; a
// chest that sinks as the abdomen rises: a negative share, the angle about
// 180°, every breath paradoxical. Noise-free at 30 fps.
TEST(RegionalBreaths, SharesAndPhaseOfClosedFormRegions) {
  struct Case {
    double a, b;
    PhaseRelation relation;
  };
  for (const Case& k :
       {Case{0.6, 0.4, PhaseRelation::Synchronous}, Case{-0.5, 1.5, PhaseRelation::Paradoxical}}) {
    const Regional r = make(k.a, k.b, 0, 0.3, 30, 0, 3);
    const BreathSummary breaths = analyse_breaths(r.whole);
    ASSERT_GE(breaths.breaths.size(), 30u);
    const RegionalSummary g = analyse_regions(r.whole, r.regions, breaths);
    ASSERT_EQ(g.breaths.size(), breaths.breaths.size());
    ASSERT_TRUE(g.thorax_share_pct && g.left_share_pct && g.taa_deg);
    EXPECT_NEAR(*g.thorax_share_pct, 100 * k.a / (k.a + k.b), 0.5) << k.a;
    EXPECT_NEAR(*g.left_share_pct, 70, 1e-6) << k.a;
    EXPECT_NEAR(*g.taa_deg, k.relation == PhaseRelation::Synchronous ? 0 : 180, 2) << k.a;
    for (const RegionalBreath& b : g.breaths) {
      ASSERT_TRUE(b.relation && b.left_ml && b.right_ml);
      EXPECT_EQ(*b.relation, k.relation) << k.a;
      // The same linear operator on every region: the partitions agree.
      EXPECT_NEAR(b.thorax_ml + b.abdomen_ml, *b.left_ml + *b.right_ml, 1e-9) << k.a;
    }
    if (k.relation == PhaseRelation::Paradoxical) EXPECT_FALSE(g.warnings.empty());
  }
}

// The paper's rate, in noise (each region σ = a tenth of its breath): the
// mean shares within 3 points, the abdomen lagging a quarter of a breath
// (0.375 s at 40 /min) measured within 10° of 90°.
TEST(RegionalBreaths, SharesInNoiseAtSevenFps) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Regional r = make(0.6, 0.4, 0, 0.5, 7, 1.5, seed);
    const BreathSummary breaths = analyse_breaths(r.whole);
    ASSERT_GE(breaths.breaths.size(), 20u) << seed;
    const RegionalSummary g = analyse_regions(r.whole, r.regions, breaths);
    ASSERT_TRUE(g.thorax_share_pct) << seed;
    EXPECT_NEAR(*g.thorax_share_pct, 60, 3) << seed;
    const Regional lag = make(0.5, 0.5, 0.375, 0.5, 30, 0.5, seed);
    const RegionalSummary h = analyse_regions(lag.whole, lag.regions, analyse_breaths(lag.whole));
    ASSERT_TRUE(h.taa_deg) << seed;
    EXPECT_NEAR(*h.taa_deg, 90, 10) << seed;
  }
}

// The recording's angle near 180° in noise: the breaths' signed angles
// averaged on the circle, then folded, are not pulled inwards as the mean of
// the folded angles is. The signed angle is positive when the abdomen lags.
TEST(RegionalBreaths, AngleAveragedOnTheCircle) {
  const Regional r = make(-0.5, 1.5, 0, 0.5, 7, 3.0, 4);
  const RegionalSummary g = analyse_regions(r.whole, r.regions, analyse_breaths(r.whole));
  ASSERT_TRUE(g.taa_deg);
  double folded = 0;
  int n = 0;
  for (const RegionalBreath& b : g.breaths)
    if (b.taa_deg) folded += *b.taa_deg, ++n;
  ASSERT_GE(n, 15);
  EXPECT_GT(*g.taa_deg, 177);
  EXPECT_LT(folded / n, *g.taa_deg);
  const Regional lag = make(0.5, 0.5, 0.2, 0.5, 30, 0, 4);
  std::vector<RegionalSample> samples;
  for (size_t i = 0; i < lag.whole.size(); ++i)
    samples.push_back({lag.whole[i].t_s, lag.regions.thorax_ml[i], lag.regions.abdomen_ml[i]});
  const BreathSummary breaths = analyse_breaths(lag.whole);
  std::vector<std::pair<double, double>> spans;
  for (const BreathEvent& e : breaths.breaths) spans.emplace_back(e.t_start_s, e.t_end_s);
  for (const BreathPhase& p : thoraco_abdominal_phase(samples, spans))
    if (p.signed_deg) EXPECT_GT(*p.signed_deg, 0);
  for (RegionalSample& x : samples) std::swap(x.thorax_ml, x.abdomen_ml);
  for (const BreathPhase& p : thoraco_abdominal_phase(samples, spans))
    if (p.signed_deg) EXPECT_LT(*p.signed_deg, 0);
}

// Each region's lag behind the whole, in closed form: thorax a·sin x and
// abdomen b·sin(x − φ) sum to R·sin(x − ψ), tan ψ = b sin φ ÷ (a + b cos φ),
// so the thorax lags the whole by −ψ and the abdomen by φ − ψ; the sides,
// each a share of the whole, by 0. Sinusoidal breaths, 20 /min, 30 fps, and
// at 7 fps in noise (σ a twentieth of the breath).
TEST(RegionalBreaths, RegionsLagTheWholeByTheirPhase) {
  constexpr double kPi = 3.14159265358979323846;
  for (const double fps : {30.0, 7.0})
    for (const double phi_deg : {0.0, 45.0, 120.0, 170.0}) {
      const double a = 0.6, b = 0.4, T = 3, phi = phi_deg * kPi / 180, sigma = fps < 10 ? 1 : 0;
      std::mt19937 rng(static_cast<unsigned>(phi_deg) + 7);
      std::normal_distribution<double> g(0, sigma);
      Regional r;
      for (double t = 0; t < 60; t += 1 / fps) {
        const double x = 2 * kPi * t / T;
        const double th = 300 + 50 * a * std::sin(x) + (sigma > 0 ? g(rng) : 0);
        const double ab = 300 + 50 * b * std::sin(x - phi) + (sigma > 0 ? g(rng) : 0);
        r.whole.push_back({t, th + ab});
        r.regions.thorax_ml.push_back(th);
        r.regions.abdomen_ml.push_back(ab);
        r.regions.left_ml.push_back(0.55 * (th + ab));
        r.regions.right_ml.push_back(0.45 * (th + ab));
      }
      const BreathSummary breaths = analyse_breaths(r.whole);
      ASSERT_GE(breaths.breaths.size(), 15u) << fps << " " << phi_deg;
      const RegionalSummary s = analyse_regions(r.whole, r.regions, breaths);
      const double psi = std::atan2(b * std::sin(phi), a + b * std::cos(phi)) * 180 / kPi;
      const double tol = sigma > 0 ? 3 : 0.5;
      ASSERT_TRUE(s.thorax_lag_deg && s.abdomen_lag_deg && s.left_lag_deg && s.right_lag_deg);
      EXPECT_NEAR(*s.thorax_lag_deg, -psi, tol) << fps << " " << phi_deg;
      EXPECT_NEAR(*s.abdomen_lag_deg, phi_deg - psi, tol) << fps << " " << phi_deg;
      EXPECT_NEAR(*s.left_lag_deg, 0, tol) << fps << " " << phi_deg;
      EXPECT_NEAR(*s.right_lag_deg, 0, tol) << fps << " " << phi_deg;
      int with_lag = 0;
      for (const RegionalBreath& k : s.breaths)
        if (k.abdomen_lag_deg) {
          ++with_lag;
          if (sigma == 0) {
            EXPECT_NEAR(*k.abdomen_lag_deg, phi_deg - psi, 1) << fps << " " << phi_deg;
          }
        }
      EXPECT_GE(with_lag, static_cast<int>(breaths.breaths.size()) - 1) << fps << " " << phi_deg;
    }
}

// A belt pair has no left and right; a column of the wrong length is an error.
TEST(RegionalBreaths, WithoutSidesAndBadLengths) {
  Regional r = make(0.6, 0.4, 0, 0.5, 30, 0, 2);
  r.regions.left_ml.clear();
  r.regions.right_ml.clear();
  const BreathSummary breaths = analyse_breaths(r.whole);
  const RegionalSummary g = analyse_regions(r.whole, r.regions, breaths);
  EXPECT_FALSE(g.left_share_pct);
  ASSERT_FALSE(g.breaths.empty());
  EXPECT_FALSE(g.breaths[0].left_ml);
  EXPECT_FALSE(g.breaths[0].left_lag_deg);
  EXPECT_FALSE(g.left_lag_deg);
  EXPECT_TRUE(g.abdomen_lag_deg);
  EXPECT_TRUE(g.thorax_share_pct);
  r.regions.abdomen_ml.pop_back();
  EXPECT_THROW(analyse_regions(r.whole, r.regions, breaths), Error);
}

}  // namespace
}  // namespace breathcam
