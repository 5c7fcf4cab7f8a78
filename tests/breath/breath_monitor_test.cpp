#include "breath/breath_monitor.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "curves.h"
#include "sim/breathing.h"

namespace breathcam {
namespace {

using test::sample;

// Ventilator breaths covering a recording of `duration` s.
sim::BreathingCurve ventilator(double vt, double rr, double it, double tau, double duration) {
  return test::ventilator(vt, rr, it, tau, 0.21, duration + 2);
}

struct Events {
  std::vector<MonitorEvent> events;
  std::vector<MonitorEvent> of(MonitorEvent::Kind kind, const std::string& alarm = "") const {
    std::vector<MonitorEvent> out;
    for (const auto& e : events)
      if (e.kind == kind && (alarm.empty() || e.alarm == alarm)) out.push_back(e);
    return out;
  }
};

Events stream(BreathMonitor& m, const std::vector<VolumeSample>& curve) {
  Events r;
  for (const auto& s : curve)
    for (auto& e : m.push(s)) r.events.push_back(e);
  for (auto& e : m.finish()) r.events.push_back(e);
  return r;
}

// Breaths found live, on the recent curve only, are the breaths found on the
// whole curve afterwards (what `process` reports).
TEST(BreathMonitor, StreamedBreathsMatchTheWholeCurve) {
  for (double vt : {500.0, 50.0, 10.0}) {
    const bool adult = vt > 100;
    const auto c = ventilator(vt, adult ? 20 : 40, adult ? 0.9 : 0.5, adult ? 0.4 : 0.15, 90);
    BreathMonitor m;
    const auto curve = sample(c, 90, 30, 2.2, 3);
    const Events r = stream(m, curve);
    // Live breaths come from the local extremum fits (no whole-breath fit on
    // every window): the same analysis of the whole curve is their reference.
    BreathOptions local;
    local.fit.enabled = false;
    const BreathSummary whole = analyse_breaths(curve, local);
    // The monitor's summary is process's analysis, the whole-breath fit with it.
    const BreathSummary fitted = m.summary();
    ASSERT_TRUE(fitted.vt_ml);
    EXPECT_NEAR(*fitted.vt_ml, vt, 0.01 * vt + 0.3) << vt << " mL";
    const auto live = r.of(MonitorEvent::Kind::Breath);
    ASSERT_EQ(live.size(), whole.breaths.size()) << vt << " mL";
    // Each breath's fit windows follow the recent median period, which may
    // differ by a sample from the whole recording's: agreement within noise.
    double live_mean = 0;
    for (size_t k = 0; k < live.size(); ++k) {
      EXPECT_NEAR(live[k].breath.t_peak_s, whole.breaths[k].t_peak_s, 0.03);
      // Within the noise (σ 2.2 mL a sample): a window a sample longer can
      // move a local fit's knot from the corner into the rise.
      EXPECT_NEAR(live[k].breath.vt_ml, whole.breaths[k].vt_ml, 0.005 * vt + 2.5);
      live_mean += live[k].breath.vt_ml / live.size();
    }
    ASSERT_TRUE(whole.vt_ml);
    EXPECT_NEAR(live_mean, *whole.vt_ml, 0.002 * vt + 0.3) << vt << " mL";
    EXPECT_TRUE(r.of(MonitorEvent::Kind::AlarmRaised).empty()) << vt << " mL";
    // Rolling figures over the last minute.
    const RollingFigures& f = m.figures();
    ASSERT_TRUE(f.rr_bpm && f.vt_ml && f.it_s);
    EXPECT_NEAR(*f.rr_bpm, adult ? 20 : 40, 0.2);
    EXPECT_NEAR(*f.vt_ml, vt, 0.05 * vt + 1.0);
  }
}

// No breath for longer than 20 s: the alarm within 1 s of that time; it
// clears with the next breath.
TEST(BreathMonitor, ApneaAlarmRaisedInTimeAndClearedByTheNextBreath) {
  sim::SpontaneousSettings sp;
  sp.apneas = {{20, 25}};
  const auto c = sim::BreathingCurve::spontaneous(sp, 70, 11);
  BreathMonitor m;
  const Events r = stream(m, sample(c, 70, 30, 1.0, 4));
  const auto raised = r.of(MonitorEvent::Kind::AlarmRaised, "apnea");
  const auto cleared = r.of(MonitorEvent::Kind::AlarmCleared, "apnea");
  ASSERT_EQ(raised.size(), 1u);
  ASSERT_EQ(cleared.size(), 1u);
  // The last breath before the pause, as the monitor saw it.
  double last_end = 0;
  for (const auto& b : m.breaths())
    if (b.t_end_s < raised[0].t_s) last_end = b.t_end_s;
  EXPECT_GT(raised[0].t_s - last_end, 20.0);
  EXPECT_LE(raised[0].t_s - last_end, 21.0);
  EXPECT_GT(last_end, 18.0);
  EXPECT_LT(last_end, 22.0);
  // Breathing resumes at 45 s; that breath is confirmed once it has ended
  // (about 46.5 s) and the next one has begun.
  EXPECT_GT(cleared[0].t_s, 45);
  EXPECT_LT(cleared[0].t_s, 49);
}

// A jump too big and fast for breathing is motion: an alarm, and no breath.
TEST(BreathMonitor, MotionIsAnAlarmNotABreath) {
  const auto c = ventilator(50, 40, 0.5, 0.15, 60);
  auto curve = sample(c, 60, 30, 1.0, 5);
  for (auto& s : curve)
    if (s.t_s > 30 && s.t_s < 30.4) s.volume_ml += 400;
  BreathMonitor m;
  const Events r = stream(m, curve);
  const auto raised = r.of(MonitorEvent::Kind::AlarmRaised, "motion");
  ASSERT_EQ(raised.size(), 1u);
  EXPECT_NEAR(raised[0].t_s, 30, 0.1);
  EXPECT_EQ(r.of(MonitorEvent::Kind::AlarmCleared, "motion").size(), 1u);
  for (const auto& b : m.breaths()) EXPECT_LT(b.vt_ml, 80) << "breath at " << b.t_peak_s;
  // Process rejects it too.
  for (const auto& b : m.summary().breaths) EXPECT_LT(b.vt_ml, 80) << "breath at " << b.t_peak_s;
}

// Samples stop (every camera lost): signal lost after 2 s, no apnea alarm
// while nothing can be judged, cleared when samples return.
TEST(BreathMonitor, SignalLostWhileNoSamplesArrive) {
  const auto c = ventilator(50, 40, 0.5, 0.15, 60);
  const auto curve = sample(c, 60, 30, 1.0, 6);
  BreathMonitor m;
  Events r;
  for (const auto& s : curve) {
    if (s.t_s > 20 && s.t_s < 50) {  // 30 s without samples; time still passes
      for (auto& e : m.tick(s.t_s)) r.events.push_back(e);
      continue;
    }
    for (auto& e : m.push(s)) r.events.push_back(e);
  }
  const auto lost = r.of(MonitorEvent::Kind::AlarmRaised, "signal_lost");
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_NEAR(lost[0].t_s, 22, 0.1);
  EXPECT_TRUE(r.of(MonitorEvent::Kind::AlarmRaised, "apnea").empty());
  const auto back = r.of(MonitorEvent::Kind::AlarmCleared, "signal_lost");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_NEAR(back[0].t_s, 50, 0.1);
}

// The patient leaves the ROI: the volume falls to the bare mattress's and
// stays there. Signal lost (not apnea, not breaths); back when the torso is.
TEST(BreathMonitor, TorsoLeavingTheRoiIsSignalLost) {
  const auto c = ventilator(50, 40, 0.5, 0.15, 70);
  auto curve = sample(c, 70, 30, 1.0, 7);
  for (auto& s : curve)
    if (s.t_s > 30 && s.t_s < 55)  // no torso: the noise around 20 mL of bedding
      s.volume_ml = 20 + (s.volume_ml - 1000 - c.volume_ml(s.t_s));
  BreathMonitor m;
  const Events r = stream(m, curve);
  const auto lost = r.of(MonitorEvent::Kind::AlarmRaised, "signal_lost");
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_NEAR(lost[0].t_s, 32, 0.2);
  const auto back = r.of(MonitorEvent::Kind::AlarmCleared, "signal_lost");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_NEAR(back[0].t_s, 55, 0.2);
  EXPECT_TRUE(r.of(MonitorEvent::Kind::AlarmRaised, "apnea").empty());
  for (const auto& b : m.breaths())
    EXPECT_FALSE(b.t_peak_s > 31 && b.t_peak_s < 55) << "breath at " << b.t_peak_s;
}

TEST(BreathMonitor, DuplicatedAndLateSamplesAreIgnored) {
  BreathMonitor m;
  m.push({1.0, 100});
  m.push({1.0, 120});
  m.push({0.5, 90});
  m.push({1.1, 101});
  ASSERT_EQ(m.curve().size(), 2u);
  EXPECT_EQ(m.curve()[1].t_s, 1.1);
}

// Regional curves arriving late, as the live thorax–abdomen line is decided
// after its first stretch: breaths before carry no regional figures, those
// after carry the window's (thorax a·sin x, abdomen b·sin(x − φ): the
// thorax's share a ÷ (a + b) at φ = 0, the phase angle φ, its label; a
// thorax sinking as the abdomen rises: 180°, paradoxical).
TEST(BreathMonitor, RegionalFiguresOnceTheRegionsArrive) {
  constexpr double kPi = 3.14159265358979323846;
  struct Case {
    double a, b, phi_deg, angle_deg;
    PhaseRelation relation;
  };
  for (const Case& c : {Case{0.6, 0.4, 0, 0, PhaseRelation::Synchronous},
                        Case{0.5, 0.5, 60, 60, PhaseRelation::Asynchronous},
                        Case{-0.5, 1.5, 0, 180, PhaseRelation::Paradoxical}}) {
    SCOPED_TRACE(c.phi_deg);
    const double fps = 15, T = 3, late_s = 20;
    std::vector<VolumeSample> curve;
    RegionalCurves regions;
    for (double t = 0; t < 60; t += 1 / fps) {
      const double x = 2 * kPi * t / T, phi = c.phi_deg * kPi / 180;
      const double th = 200 + 40 * c.a * std::sin(x), ab = 200 + 40 * c.b * std::sin(x - phi);
      curve.push_back({t, th + ab});
      regions.thorax_ml.push_back(th), regions.abdomen_ml.push_back(ab);
      regions.left_ml.push_back(0.45 * (th + ab)), regions.right_ml.push_back(0.55 * (th + ab));
    }
    BreathMonitor m;
    std::vector<std::pair<MonitorEvent, bool>> breaths;  // and whether regions had come
    bool given = false;
    for (const VolumeSample& s : curve) {
      if (!given && s.t_s >= late_s) {  // every sample so far, at once
        const size_t n = &s - curve.data();
        auto head = [n](const std::vector<double>& v) {
          return std::vector<double>(v.begin(), v.begin() + n);
        };
        m.add_regions({curve.begin(), curve.begin() + n},
                      {head(regions.thorax_ml), head(regions.abdomen_ml), head(regions.left_ml),
                       head(regions.right_ml)});
        given = true;
      }
      if (given) {
        const size_t k = &s - curve.data();
        m.add_regions({s}, {{regions.thorax_ml[k]},
                            {regions.abdomen_ml[k]},
                            {regions.left_ml[k]},
                            {regions.right_ml[k]}});
      }
      for (const MonitorEvent& e : m.push(s))
        if (e.kind == MonitorEvent::Kind::Breath) breaths.push_back({e, given});
    }
    ASSERT_GE(breaths.size(), 15u);
    int with = 0;
    for (const auto& [e, after] : breaths) {
      if (!after) {
        EXPECT_FALSE(e.regional) << e.t_s;
        EXPECT_FALSE(e.figures.taa_deg) << e.t_s;
        continue;
      }
      if (e.breath.t_start_s < 0.5) continue;  // before the regional curves begin
      ASSERT_TRUE(e.regional && e.regional->taa_deg && e.figures.taa_deg) << e.t_s;
      ++with;
      EXPECT_NEAR(*e.regional->taa_deg, c.angle_deg, 2) << e.t_s;
      EXPECT_NEAR(*e.figures.taa_deg, c.angle_deg, 2) << e.t_s;
      ASSERT_TRUE(e.figures.phase_relation && e.figures.left_share_pct) << e.t_s;
      EXPECT_EQ(*e.figures.phase_relation, c.relation) << e.t_s;
      EXPECT_NEAR(*e.figures.left_share_pct, 45, 0.5) << e.t_s;
      if (c.phi_deg == 0) {
        ASSERT_TRUE(e.figures.thorax_share_pct);
        EXPECT_NEAR(*e.figures.thorax_share_pct, 100 * c.a / (c.a + c.b), 1) << e.t_s;
      }
    }
    EXPECT_GE(with, 10);
  }
}

}  // namespace
}  // namespace breathcam
