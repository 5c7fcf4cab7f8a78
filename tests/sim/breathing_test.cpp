#include "sim/breathing.h"

#include <algorithm>
#include <cmath>

#include "sim/presets.h"
#include "sim/simulation.h"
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

// Eq. 4 over the breaths complete in the span: a ventilator's set rate; a
// breath cut by either end is left out, and fewer than two give 0.
TEST(TrueRate, CountsTheBreathsCompleteInTheSpan) {
  VentilatorSettings v;                                   // 20 /min: a breath every 3 s
  v.pause_s = 0.2;                                        // the peak is where inspiratory flow ends
  const auto c = BreathingCurve::ventilator(v, 30, 1.0);  // breaths start at −1, 2, 5, …
  EXPECT_NEAR(true_rate_bpm(c.breaths(), 0, 30), 20.0, 1e-9);
  EXPECT_NEAR(true_rate_bpm(c.breaths(), 2, 8), 20.0, 1e-9);  // the breaths at 2 and 5
  EXPECT_EQ(true_rate_bpm(c.breaths(), 2, 7.9), 0.0);         // the one at 5 ends at 8
  EXPECT_EQ(true_rate_bpm(c.breaths(), 0, 1), 0.0);
}

TEST(Ventilator, ExpirationIsExponentialWithTimeConstant) {
  VentilatorSettings s{100, 30, 0.9, 0.3};
  const BreathingCurve c = BreathingCurve::ventilator(s, 10, 0.0);
  const Breath& b = c.breaths()[1];
  const double tail = std::exp(-b.te_s / b.tau_s);
  const double v1 = c.volume_ml(b.t_peak_s() + 0.3) / 100 * (1 - tail) + tail;
  EXPECT_NEAR(v1, std::exp(-1.0), 1e-9);
}

// Pressure control: V = Vt·(1 − e^(−s/τi)) / (1 − e^(−Tf/τi)) over the flow time Tf.
double decelerating(double vt, double s, double tf, double taui) {
  return vt * (1 - std::exp(-s / taui)) / (1 - std::exp(-tf / taui));
}
// Passive expiration e after the end of inspiration (the pause included).
double expiration(double vt, double e, double te, double tau) {
  const double tail = std::exp(-te / tau);
  return vt * (std::exp(-e / tau) - tail) / (1 - tail);
}

VentilatorSettings pressure_control(double vt, double rr, double it, double tau, double taui,
                                    double pause = 0) {
  VentilatorSettings s{vt, rr, it, tau};
  s.mode = VentilationMode::PressureControl;
  s.insp_tau_s = taui;
  s.pause_s = pause;
  return s;
}

TEST(PressureControl, DeceleratingRiseMatchesTheClosedFormAndReachesVt) {
  const BreathingCurve c =
      BreathingCurve::ventilator(pressure_control(450, 16, 1.0, 0.4, 0.25), 30, 0.3);
  const auto& bs = c.breaths();
  ASSERT_GE(bs.size(), 8u);
  const Breath& b = bs[2];
  EXPECT_EQ(b.flow, InspiratoryFlow::Decelerating);
  EXPECT_DOUBLE_EQ(b.insp_tau_s, 0.25);
  EXPECT_DOUBLE_EQ(b.ti_s, 1.0);
  EXPECT_DOUBLE_EQ(b.te_s, 3.75 - 1.0);
  EXPECT_DOUBLE_EQ(b.t_peak_s(), b.t_start_s + 1.0);
  for (double s : {0.01, 0.1, 0.25, 0.4, 0.5, 0.7, 0.9, 0.99})
    EXPECT_NEAR(c.volume_ml(b.t_start_s + s), decelerating(450, s, 1.0, 0.25), 1e-9) << s;
  // One time constant in: 1 − 1/e of the way, scaled by 1/(1 − e^(−4)).
  EXPECT_NEAR(c.volume_ml(b.t_start_s + 0.25), 450 * (1 - std::exp(-1.0)) / (1 - std::exp(-4.0)),
              1e-9);
  EXPECT_DOUBLE_EQ(c.volume_ml(b.t_peak_s()), 450.0);
  EXPECT_NEAR(c.volume_ml(b.t_peak_s() - 1e-9), 450.0, 1e-5);
  // The maximum over a fine scan is Vt, first reached at the peak.
  double vmax = 0, tmax = 0;
  for (double t = b.t_start_s; t < b.t_end_s(); t += 1e-4) {
    if (c.volume_ml(t) > vmax) {
      vmax = c.volume_ml(t);
      tmax = t;
    }
  }
  EXPECT_NEAR(vmax, 450.0, 0.05);
  EXPECT_NEAR(tmax, b.t_peak_s(), 2e-4);
}

TEST(PressureControl, InspiratoryTimeConstantDefaultsToTheExpiratoryOne) {
  VentilatorSettings s = pressure_control(80, 30, 0.6, 0.15, 0.0);
  const BreathingCurve c = BreathingCurve::ventilator(s, 10, 0.0);
  const Breath& b = c.breaths()[1];
  EXPECT_DOUBLE_EQ(b.insp_tau_s, 0.15);
  EXPECT_NEAR(c.volume_ml(b.t_start_s + 0.2), decelerating(80, 0.2, 0.6, 0.15), 1e-9);
}

TEST(PressureControl, FlowDeceleratesThroughoutInspiration) {
  const BreathingCurve c =
      BreathingCurve::ventilator(pressure_control(80, 30, 0.6, 0.15, 0.12), 10, 0.0);
  const Breath& b = c.breaths()[1];
  const double h = 1e-3;
  double last = INFINITY;
  for (double s = 0.5 * h; s + h < b.flow_s(); s += h) {
    const double flow = (c.volume_ml(b.t_start_s + s + h) - c.volume_ml(b.t_start_s + s)) / h;
    EXPECT_GT(flow, 0) << s;
    EXPECT_LT(flow, last) << s;
    last = flow;
  }
  // From about Vt/(τi(1 − e^(−Tf/τi))) at the start to e^(−Tf/τi) of that at the end.
  const double q0 = 80 / (0.12 * (1 - std::exp(-0.6 / 0.12)));
  EXPECT_NEAR((c.volume_ml(b.t_start_s + h) - c.volume_ml(b.t_start_s)) / h, q0, 0.01 * q0);
  EXPECT_NEAR(last, q0 * std::exp(-0.6 / 0.12), 0.02 * q0 * std::exp(-0.6 / 0.12));
}

TEST(PressureControl, PauseHoldsThePlateauThenTheSameExpiration) {
  // IT 1.0 s set, 0.3 s of it an end-inspiratory pause: 0.7 s of flow.
  const BreathingCurve c =
      BreathingCurve::ventilator(pressure_control(400, 20, 1.0, 0.4, 0.2, 0.3), 20, 1.1);
  const Breath& b = c.breaths()[2];
  EXPECT_DOUBLE_EQ(b.ti_s, 1.0);
  EXPECT_DOUBLE_EQ(b.pause_s, 0.3);
  EXPECT_DOUBLE_EQ(b.flow_s(), 0.7);
  EXPECT_DOUBLE_EQ(b.t_peak_s(), b.t_start_s + 0.7);
  EXPECT_DOUBLE_EQ(b.t_end_s(), b.t_start_s + 3.0);
  for (double s : {0.05, 0.2, 0.35, 0.6, 0.69})
    EXPECT_NEAR(c.volume_ml(b.t_start_s + s), decelerating(400, s, 0.7, 0.2), 1e-9) << s;
  for (double s = 0.7; s <= 1.0; s += 0.01)
    EXPECT_DOUBLE_EQ(c.volume_ml(b.t_start_s + s), 400.0) << s;
  for (double e : {0.0, 0.1, 0.4, 1.0, 1.9})
    EXPECT_NEAR(c.volume_ml(b.t_start_s + 1.0 + e), expiration(400, e, 2.0, 0.4), 1e-9) << e;
  // Expiration is the volume-control one with the same IT, bit for bit.
  const BreathingCurve vc = BreathingCurve::ventilator({400, 20, 1.0, 0.4}, 20, 1.1);
  for (double e = 0; e < 2.0; e += 0.05)
    EXPECT_EQ(c.volume_ml(b.t_start_s + 1.0 + e), vc.volume_ml(b.t_start_s + 1.0 + e)) << e;
}

TEST(PressureControl, ContinuousAtEveryPhaseBoundary) {
  for (double pause : {0.0, 0.3}) {
    const BreathingCurve c =
        BreathingCurve::ventilator(pressure_control(400, 20, 1.0, 0.4, 0.2, pause), 20, 0.4);
    const Breath& b = c.breaths()[3];
    // Steepest slope: the initial inspiratory flow, under 2.2 L/s here.
    const double eps = 1e-9, tol = 1e-5;
    for (double t : {b.t_start_s, b.t_peak_s(), b.t_start_s + b.ti_s, b.t_end_s()})
      EXPECT_NEAR(c.volume_ml(t - eps), c.volume_ml(t + eps), tol) << "pause " << pause << " " << t;
    EXPECT_NEAR(c.volume_ml(b.t_start_s), 0.0, tol);
    EXPECT_NEAR(c.volume_ml(b.t_end_s() - eps), 0.0, tol);
  }
}

TEST(Ventilator, DefaultsKeepVolumeControlWithoutPause) {
  const VentilatorSettings d;
  EXPECT_EQ(d.mode, VentilationMode::VolumeControl);
  EXPECT_EQ(d.pause_s, 0.0);
  EXPECT_EQ(d.insp_tau_s, 0.0);
  const BreathingCurve c = BreathingCurve::ventilator({350, 20, 0.9, 0.4}, 30, 0.7);
  for (const Breath& b : c.breaths()) {
    EXPECT_EQ(b.flow, InspiratoryFlow::Constant);
    EXPECT_EQ(b.pause_s, 0.0);
    EXPECT_EQ(b.t_peak_s(), b.t_start_s + b.ti_s);
  }
  // The constant-flow rise and the expiration, computed as they always were.
  const Breath& b = c.breaths()[4];
  for (double s : {0.001, 0.2, 0.45, 0.8999}) {
    const double t = b.t_start_s + s;
    EXPECT_EQ(c.volume_ml(t), b.vt_ml * ((t - b.t_start_s) / b.ti_s)) << s;
  }
  for (double e : {0.0, 0.3, 1.0, 2.0}) {
    const double t = b.t_start_s + b.ti_s + e;
    const double tail = std::exp(-b.te_s / b.tau_s);
    const double want =
        b.vt_ml * (std::exp(-(t - b.t_start_s - b.ti_s) / b.tau_s) - tail) / (1 - tail);
    EXPECT_EQ(c.volume_ml(t), want) << e;
  }
}

TEST(Ventilator, VolumeControlWithPauseRisesLinearlyOverTheFlowTime) {
  VentilatorSettings s{300, 20, 1.0, 0.4};
  s.pause_s = 0.25;
  const BreathingCurve c = BreathingCurve::ventilator(s, 10, 0.0);
  const Breath& b = c.breaths()[1];
  EXPECT_EQ(b.flow, InspiratoryFlow::Constant);
  EXPECT_NEAR(c.volume_ml(b.t_start_s + 0.375), 150.0, 1e-9);
  EXPECT_DOUBLE_EQ(b.t_peak_s(), b.t_start_s + 0.75);
  EXPECT_DOUBLE_EQ(c.volume_ml(b.t_start_s + 0.9), 300.0);
}

TEST(Ventilator, RejectsAPauseAsLongAsIT) {
  EXPECT_THROW(BreathingCurve::ventilator(pressure_control(400, 20, 1.0, 0.4, 0.2, 1.0), 10, 0),
               Error);
  EXPECT_THROW(BreathingCurve::ventilator(pressure_control(400, 20, 1.0, 0.4, 0.2, -0.1), 10, 0),
               Error);
  EXPECT_THROW(BreathingCurve::ventilator(pressure_control(400, 20, 1.0, 0.4, -0.2), 10, 0), Error);
  Breath b{0, 1.0, 2.0, 100, 0.4, InspiratoryFlow::Decelerating, 1.5, 0.2};
  EXPECT_THROW(BreathingCurve({b}), Error);
}

TEST(Presets, PressureControlSessionsCarryTheirSettingsAndReferences) {
  PresetOptions o;
  o.duration_s = 10;
  o.fps = 7;
  const Preset p = make_preset("pressure-control", o);
  ASSERT_EQ(p.sessions.size(), 4u);
  EXPECT_EQ(p.sessions[0].name, "calib");
  struct Want {
    const char* name;
    double vt, rr, it, taui, pause;
  };
  const Want want[] = {{"pc01", 450, 16, 1.0, 0.25, 0},
                       {"pc02", 80, 30, 0.6, 0.12, 0},
                       {"pc03", 400, 20, 1.0, 0.2, 0.3}};
  for (int k = 0; k < 3; ++k) {
    const NamedSession& ns = p.sessions[k + 1];
    const Want& w = want[k];
    EXPECT_EQ(ns.name, w.name);
    ASSERT_TRUE(ns.reference.has_value()) << ns.name;
    EXPECT_EQ(ns.reference->vt_ml, w.vt);
    EXPECT_EQ(ns.reference->rr_bpm, w.rr);
    EXPECT_EQ(ns.reference->it_s, w.it);  // the set IT, pause included
    ASSERT_TRUE(ns.spec.ventilator.has_value()) << ns.name;
    EXPECT_FALSE(ns.spec.spontaneous.has_value());
    const VentilatorSettings& v = *ns.spec.ventilator;
    EXPECT_EQ(v.mode, VentilationMode::PressureControl);
    EXPECT_EQ(v.insp_tau_s, w.taui);
    EXPECT_EQ(v.pause_s, w.pause);
    EXPECT_NE(ns.notes.find("pressure control"), std::string::npos) << ns.notes;
  }
  EXPECT_NE(preset_help().find("pressure-control"), std::string::npos);
  const auto names = preset_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "pressure-control"), names.end());

  // The truth of the paused session: peak at the end of the flow, IT with the pause.
  const SimulatedSession s(p.sessions[3].spec);
  const auto truth = s.true_breaths();
  ASSERT_GE(truth.size(), 3u);
  for (const TrueBreath& t : truth) {
    EXPECT_NEAR(t.it_s, 1.0, 1e-12);
    EXPECT_NEAR(t.pause_s, 0.3, 1e-12);
    EXPECT_NEAR(t.t_peak_s - t.t_start_s, 0.7, 1e-12);
    EXPECT_NEAR(t.t_end_s - t.t_start_s, 3.0, 1e-12);
    EXPECT_NEAR(s.torso_volume_ml(t.t_peak_s + 0.15) - s.torso_volume_ml(t.t_start_s), 400, 1e-6);
  }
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

// A braked expiration (the muscles' pressure released linearly over 0.5 s):
// the lung's response to that ramp, V/Vt = 1 − (x + e^(−x) − 1)/β during the
// release and e^(−x)·(e^β − 1)/β after (x = e/τ, β = 0.5/τ), rescaled to
// reach the baseline at the breath's end. Its flow is zero at the peak and
// largest at the release's end; the volume and the flow are continuous.
TEST(Spontaneous, BrakedExpirationIsTheLungsResponseToALinearRelease) {
  const double vt = 400, tau = 0.4, brake = 0.5, te = 2.4;
  const BreathingCurve c(
      {Breath{1.0, 1.6, te, vt, tau, InspiratoryFlow::HalfSine, 0, 0, Expiration::Passive, brake}});
  const Breath& b = c.breaths()[0];
  const double beta = brake / tau;
  const auto left = [&](double e) {
    const double x = e / tau;
    return e < brake ? 1 - (x + std::expm1(-x)) / beta : std::exp(-x) * std::expm1(beta) / beta;
  };
  const double tail = left(te);
  for (double e : {0.0, 0.1, 0.3, 0.5, 0.8, 1.5, 2.3})
    EXPECT_NEAR(c.volume_ml(b.t_peak_s() + e), vt * (left(e) - tail) / (1 - tail), 1e-9) << e;
  EXPECT_NEAR(c.volume_ml(b.t_end_s() - 1e-9), 0, 1e-6);
  const auto flow = [&](double t) {
    return (c.volume_ml(t + 1e-6) - c.volume_ml(t - 1e-6)) / 2e-6;
  };
  EXPECT_NEAR(flow(b.t_peak_s() + 1e-5), 0, 0.1);  // mL/s, against a peak flow of ~300
  double peak_flow = 0, t_peak_flow = 0;
  for (double e = 0.001; e < te; e += 0.001)
    if (-flow(b.t_peak_s() + e) > peak_flow) peak_flow = -flow(b.t_peak_s() + e), t_peak_flow = e;
  EXPECT_NEAR(t_peak_flow, brake, 0.002);
  EXPECT_NEAR(flow(b.t_peak_s() + brake - 1e-4), flow(b.t_peak_s() + brake + 1e-4), 0.5);
  // No release time: the passive exponential, bit for bit.
  const BreathingCurve passive({Breath{1.0, 1.6, te, vt, tau, InspiratoryFlow::HalfSine}});
  const BreathingCurve zero(
      {Breath{1.0, 1.6, te, vt, tau, InspiratoryFlow::HalfSine, 0, 0, Expiration::Passive, 0}});
  for (double t = 2.6; t < 5; t += 0.1) EXPECT_EQ(zero.volume_ml(t), passive.volume_ml(t));
  // The release must end within the expiration.
  EXPECT_THROW(BreathingCurve({Breath{1.0, 1.6, te, vt, tau, InspiratoryFlow::HalfSine, 0, 0,
                                      Expiration::Passive, te}}),
               Error);
}

}  // namespace
}  // namespace breathcam::sim
