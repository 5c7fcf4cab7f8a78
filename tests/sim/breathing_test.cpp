#include "sim/breathing.h"

#include <algorithm>
#include <cmath>

#include "test_util.h"

namespace breathcam::sim {
namespace {

TEST(Ventilator, PeakToTroughIsVtAndTimingIsExact) {
  VentilatorSettings s{350, 20, 0.9, 0.4};
  const BreathingCurve c = BreathingCurve::ventilator(s, 30, 0.7);
  const auto& b = c.breaths();
  ASSERT_GE(b.size(), 10u);
  for (size_t i = 1; i < b.size(); ++i)
    EXPECT_NEAR(b[i].t_start_s - b[i - 1].t_start_s, 3.0, 1e-12);
  const Breath& br = b[3];
  EXPECT_NEAR(c.volume_ml(br.t_start_s + 1e-9), 0.0, 1e-4);
  EXPECT_NEAR(c.volume_ml(br.t_peak_s()), 350.0, 1e-6);
  EXPECT_NEAR(c.volume_ml(br.t_start_s + 0.45), 175.0, 1e-9);  // constant flow: linear rise
  EXPECT_NEAR(c.volume_ml(br.t_end_s() - 1e-9), 0.0, 1e-4);    // back to the start volume
  // The maximum over a fine scan is at the peak, and equals Vt.
  double vmax = 0, tmax = 0;
  for (double t = br.t_start_s; t < br.t_end_s(); t += 1e-4) {
    if (c.volume_ml(t) > vmax) {
      vmax = c.volume_ml(t);
      tmax = t;
    }
  }
  EXPECT_NEAR(vmax, 350.0, 0.05);
  EXPECT_NEAR(tmax, br.t_peak_s(), 2e-4);
}

TEST(Ventilator, ExpirationIsExponentialWithTimeConstant) {
  VentilatorSettings s{100, 30, 0.9, 0.3};
  const BreathingCurve c = BreathingCurve::ventilator(s, 10, 0.0);
  const Breath& b = c.breaths()[1];
  const double tail = std::exp(-b.te_s / b.tau_s);
  const double v1 = c.volume_ml(b.t_peak_s() + 0.3) / 100 * (1 - tail) + tail;
  EXPECT_NEAR(v1, std::exp(-1.0), 1e-9);
}

TEST(Spontaneous, VariesBreathToBreathAndPausesForApnea) {
  SpontaneousSettings s;
  s.apneas.push_back({20, 25});
  const BreathingCurve c = BreathingCurve::spontaneous(s, 90, 7);
  std::vector<double> periods, vts;
  for (size_t i = 1; i < c.breaths().size(); ++i) {
    const Breath& b = c.breaths()[i];
    EXPECT_FALSE(b.t_start_s < 45 && b.t_end_s() > 20)
        << "breath inside the apnea at " << b.t_start_s;
    vts.push_back(b.vt_ml);
    if (b.t_start_s > 46 || b.t_end_s() < 19) periods.push_back(b.ti_s + b.te_s);
  }
  const auto [pmin, pmax] = std::minmax_element(periods.begin(), periods.end());
  EXPECT_GT(*pmax - *pmin, 0.2);  // not a metronome
  double mean = 0;
  for (double v : vts) mean += v / vts.size();
  EXPECT_NEAR(mean, 30, 3);
  for (double t = 20; t < 45; t += 0.1) EXPECT_EQ(c.volume_ml(t), 0.0);
  // Same seed, same breaths.
  const BreathingCurve d = BreathingCurve::spontaneous(s, 90, 7);
  EXPECT_EQ(d.breaths().size(), c.breaths().size());
  EXPECT_DOUBLE_EQ(d.breaths()[5].vt_ml, c.breaths()[5].vt_ml);
}

}  // namespace
}  // namespace breathcam::sim
