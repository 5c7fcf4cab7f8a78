// The per-sample noise model (breath/sample_noise.h): white or AR(1), its
// lag-1 correlation measured from the residuals at lags 1 and 3, and what
// the breath analysis does with correlated noise alone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "breath/breath_analysis.h"
#include "breath/rate_estimate.h"
#include "breath/sample_noise.h"

namespace breathcam {
namespace {

// n samples at fps of AR(1) noise of marginal σ 1 and lag-1 correlation rho,
// plus a sine of peak-to-peak amplitude pp at bpm.
std::vector<VolumeSample> ar_curve(double rho, int n, double fps, unsigned seed, double pp = 0,
                                   double bpm = 15) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::vector<VolumeSample> c;
  double ar = g(rng);
  for (int i = 0; i < n; ++i) {
    ar = rho * ar + std::sqrt(1 - rho * rho) * g(rng);
    const double t = i / fps;
    c.push_back({t, 100 + ar + 0.5 * pp * std::sin(2 * M_PI * bpm / 60 * t)});
  }
  return c;
}

// The density's mean over ω ∈ [0, π] is the marginal variance ÷ σ², where
// σ is what the lag-1 residuals see: 1.5 / (1.5 − 2ρ + ρ²/2); at ω = 0 it is
// 1.5 (1 + ρ) / ((1 − ρ)(1.5 − 2ρ + ρ²/2)).
TEST(SampleNoise, DensityOfAnAutoregressionInClosedForm) {
  for (double rho : {0.0, 0.3, 0.7}) {
    SampleNoise n;
    n.sigma = 1, n.rho = rho;
    const double g1 = 1.5 - 2 * rho + 0.5 * rho * rho;
    const int K = 20000;
    double mean = 0;
    for (int k = 0; k < K; ++k) mean += n.relative_density(M_PI * (k + 0.5) / K) / K;
    EXPECT_NEAR(mean, 1.5 / g1, 1e-3 * 1.5 / g1) << rho;
    EXPECT_NEAR(n.relative_density(0), 1.5 * (1 + rho) / ((1 - rho) * g1), 1e-9) << rho;
  }
}

// White noise is taken for white: rho 0 on most curves, and small on the rest.
TEST(SampleNoise, WhiteNoiseIsWhite) {
  int correlated = 0;
  for (unsigned seed = 0; seed < 40; ++seed) {
    const SampleNoise n = sample_noise(ar_curve(0, 975, 15, 100 + seed));
    EXPECT_LT(n.rho, 0.1) << seed;
    correlated += n.rho > 0;
    EXPECT_NEAR(n.sigma, 1, 0.15) << seed;
  }
  EXPECT_LE(correlated, 12);  // 16 % expected at one standard error
}

// AR(1) noise: rho is found, at or below the truth (a lower bound), and
// never much above it.
TEST(SampleNoise, AutoregressionFoundAtOrBelowItsCorrelation) {
  for (double rho : {0.3, 0.7}) {
    int below = 0;
    for (unsigned seed = 0; seed < 20; ++seed) {
      const SampleNoise n = sample_noise(ar_curve(rho, 975, 15, 200 + seed));
      EXPECT_GT(n.rho, rho - 0.3) << rho << " seed " << seed;
      EXPECT_LT(n.rho, rho + 0.12) << rho << " seed " << seed;
      below += n.rho <= rho;
    }
    EXPECT_GE(below, 14) << rho;
  }
}

// A fast breath sampled coarsely enters the residuals as a correlation. The
// spectrum's lines take it out, or the correlation is not measured: white
// noise under a 40 /min breath at 7 fps is still white.
TEST(SampleNoise, ACoarselySampledBreathIsNoCorrelation) {
  for (unsigned seed = 0; seed < 5; ++seed) {
    const auto c = ar_curve(0, 455, 7, 300 + seed, 10, 40);
    EXPECT_GT(sample_noise(c).rho, 0.5) << seed;  // without the lines: the breath
    EXPECT_LT(estimate_rate(c).noise.rho, 0.1) << seed;
  }
}

// Correlated noise alone is no breathing (before the noise model: a rate on
// 38 of 40 such curves in bench/noise_colour_rates).
TEST(SampleNoise, CorrelatedNoiseAloneGivesNoRate) {
  int rates = 0;
  for (unsigned seed = 0; seed < 20; ++seed) {
    const BreathSummary s = analyse_breaths(ar_curve(0.7, 975, 15, 400 + seed));
    rates += s.rr_bpm.has_value();
    if (s.rr_bpm) std::printf("seed %u: %.2f /min (%s)\n", seed, *s.rr_bpm, s.rr_source.c_str());
  }
  EXPECT_LE(rates, 3);  // measured: 1 of 20
}

}  // namespace
}  // namespace breathcam
