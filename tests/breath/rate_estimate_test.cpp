// The spectral rate (estimate_rate) on curves of known sinusoids in white noise.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "breath/rate_estimate.h"

namespace breathcam {
namespace {

// 60 s at 15 Hz: sinusoids of amplitude a1 at 20 /min and a2 at 40 /min,
// white noise of σ 5.
std::vector<VolumeSample> two_lines(double a1, double a2, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, 5);
  std::vector<VolumeSample> c;
  for (int i = 0; i < 900; ++i) {
    const double t = i / 15.0;
    c.push_back(
        {t, a1 * std::sin(2 * M_PI * t / 3) + a2 * std::sin(2 * M_PI * t / 1.5 + 1) + noise(rng)});
  }
  return c;
}

// A line at half the rate with 35 % of its power (amplitude ratio 0.59) is
// too weak to be taken for the fundamental (subharmonic_power_share 0.5), and
// is measured: its share of the rate's power, and its rate. Without it the
// share is 0: noise alone there is no rhythm.
TEST(RateEstimate, MeasuresTheShareOfARhythmAtHalfTheRate) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const RateEstimate with = estimate_rate(two_lines(5.9, 10, seed));
    ASSERT_TRUE(with.rate_bpm) << seed;
    EXPECT_NEAR(*with.rate_bpm, 40, 0.3) << seed;
    EXPECT_NEAR(with.subharmonic_share, 0.35, 0.1) << seed;
    EXPECT_NEAR(with.subharmonic_bpm, 20, 0.3) << seed;

    const RateEstimate without = estimate_rate(two_lines(0, 10, seed));
    ASSERT_TRUE(without.rate_bpm) << seed;
    EXPECT_NEAR(*without.rate_bpm, 40, 0.3) << seed;
    EXPECT_EQ(without.subharmonic_share, 0) << seed;
  }
}

}  // namespace
}  // namespace breathcam
