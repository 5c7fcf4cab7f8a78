// The recording's figures from given breaths and a given spectrum
// (detail::summarise): which rate is reported, and when none.
#include <gtest/gtest.h>

#include <string>
#include <utility>

#include "breath/detail/summary.h"

namespace breathcam {
namespace {

// Clear breaths (10 σ on the detection curve) every `period_s` from t = 1 s,
// and a robust rhythm at `rhythm_bpm` beyond doubt (false-alarm chance
// 10⁻¹⁸), standing out of the fitted background (10⁻³), over a 60 s curve.
BreathSummary summarised(int breaths, double period_s, double rhythm_bpm,
                         double subharmonic_share) {
  BreathSummary r;
  for (int i = 0; i < breaths; ++i) {
    BreathEvent b;
    b.t_peak_s = 1 + i * period_s;
    b.t_start_s = b.t_peak_s - 0.4 * period_s, b.t_end_s = b.t_peak_s + 0.6 * period_s;
    b.insp_ml = b.exp_ml = b.vt_ml = 100;
    b.it_s = 0.4 * period_s, b.te_s = 0.6 * period_s;
    r.breaths.push_back(b);
  }
  r.noise_ml = 1;
  r.spectral.searched = true;
  r.spectral.rate_bpm = rhythm_bpm;
  r.spectral.robust = true;
  r.spectral.false_alarm = 1e-18;
  r.spectral.coloured_false_alarm = 1e-3;
  r.spectral.subharmonic_share = subharmonic_share;
  r.spectral.subharmonic_bpm = subharmonic_share > 0 ? rhythm_bpm / 2 : 0;
  const std::vector<double> swing(breaths, 10.0);
  detail::summarise(r, swing, 1.0, 0, 60, BreathOptions{});
  return r;
}

bool warned(const BreathSummary& r, const std::string& what) {
  for (const std::string& w : r.warnings)
    if (w.find(what) != std::string::npos) return true;
  return false;
}

// 25 clear breaths 2.3 s apart (26 /min) where the spectrum's strongest
// rhythm, 39.2 /min, expects 36 intervals: with a rhythm at its half holding
// 73 % of its power, the strongest peak may be the breaths' harmonic, so no
// rate; without one, the breaths were merged and the rhythm's rate stands.
TEST(BreathSummary, FewerClearBreathsAndAStrongSubharmonicGiveNoRate) {
  const BreathSummary doubt = summarised(25, 2.3, 39.2, 0.73);
  EXPECT_FALSE(doubt.rr_bpm);
  EXPECT_TRUE(warned(doubt, "the rate may be either")) << doubt.warnings.front();
  EXPECT_TRUE(doubt.breaths.empty());

  const BreathSummary weak_subharmonic = summarised(25, 2.3, 39.2, 0.3);
  ASSERT_TRUE(weak_subharmonic.rr_bpm);
  EXPECT_DOUBLE_EQ(*weak_subharmonic.rr_bpm, 39.2);
  EXPECT_EQ(weak_subharmonic.rr_source, "spectrum");
  EXPECT_TRUE(warned(weak_subharmonic, "split or merged"));
}

// Clear breaths nearer the rhythm's count than its half's were split or
// merged, and the rhythm's rate stands, however strong the sub-harmonic: more
// than it expects (40 breaths 1.3 s apart for 33 intervals at 39.2 /min), or
// a few fewer (33 breaths 1.65 s apart for 34.5).
TEST(BreathSummary, ClearBreathsNearerTheRhythmsCountKeepItsRate) {
  for (const auto& [breaths, period] : {std::pair{40, 1.3}, std::pair{33, 1.65}}) {
    const BreathSummary r = summarised(breaths, period, 39.2, 0.73);
    ASSERT_TRUE(r.rr_bpm) << breaths;
    EXPECT_DOUBLE_EQ(*r.rr_bpm, 39.2) << breaths;
    EXPECT_EQ(r.rr_source, "spectrum") << breaths;
    EXPECT_TRUE(warned(r, "split or merged")) << breaths;
  }
}

}  // namespace
}  // namespace breathcam
