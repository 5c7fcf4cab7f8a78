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

}  // namespace
}  // namespace breathcam
