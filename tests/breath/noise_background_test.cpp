// The periodogram's noise background (detail/noise_background.h) against a
// known spectrum: exponential ordinates around white + c·f^−alpha, with a
// comb of strong peaks (a rhythm and its harmonics) that the fit must trim.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "breath/detail/noise_background.h"

namespace breathcam::detail {
namespace {

TEST(NoiseBackground, RecoversWhitePlusPowerLawDespiteARhythm) {
  std::mt19937_64 rng(7);
  std::exponential_distribution<double> e(1.0);
  const double df = 0.001, white = 2.0, c = 40.0, alpha = 2.0, f_ref = 0.1;
  std::vector<double> p(3000);
  for (size_t k = 1; k < p.size(); ++k)
    p[k] = e(rng) * (white + c * std::pow(k * df / f_ref, -alpha));
  // A rhythm at 0.3 Hz with five harmonics, 200 times its background.
  for (int h = 1; h <= 5; ++h)
    for (int j = -3; j <= 3; ++j) p[300 * h + j] *= 200;
  NoiseBackgroundOptions o;
  o.trim_halfwidth = 8;
  const NoiseBackground b = fit_noise_background(p, df, 30, 2500, o);
  EXPECT_NEAR(b.alpha, alpha, 0.3);
  for (double f : {0.05, 0.1, 0.3, 1.0, 2.0}) {
    const double truth = white + c * std::pow(f / f_ref, -alpha);
    EXPECT_NEAR(b(f) / truth, 1.0, 0.15) << f << " Hz";
  }
}

TEST(NoiseBackground, WhiteNoiseGivesAFlatBackground) {
  std::mt19937_64 rng(8);
  std::exponential_distribution<double> e(1.0);
  std::vector<double> p(2000);
  for (double& v : p) v = 5.0 * e(rng);
  const NoiseBackground b = fit_noise_background(p, 0.001, 20, 1900);
  for (double f : {0.03, 0.3, 1.5}) EXPECT_NEAR(b(f), 5.0, 0.5) << f << " Hz";
}

}  // namespace
}  // namespace breathcam::detail
