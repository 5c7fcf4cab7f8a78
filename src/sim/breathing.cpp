#include "sim/breathing.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "io/error.h"

namespace breathcam::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;

// The share of the volume left e after the peak of a passive expiration: the
// lung (τ = R·C) driven by a muscle pressure that falls linearly to zero over
// brake (0: at once, e^(−e/τ)). The exponential response to that ramp:
// 1 − (x + e^(−x) − 1)/β while it lasts, e^(−x)·(e^β − 1)/β after, x = e/τ, β = brake/τ.
double passive_remaining(double e, double tau, double brake) {
  const double x = e / tau, beta = brake / tau;
  if (beta <= 0) return std::exp(-x);
  if (x < beta) return 1 - (x + std::expm1(-x)) / beta;
  return std::exp(-x) * std::expm1(beta) / beta;
}

double breath_volume(const Breath& b, double t) {
  const double s = t - b.t_start_s;
  if (s <= 0 || s >= b.ti_s + b.te_s) return 0;
  const double tf = b.flow_s();  // == ti_s exactly without a pause
  if (s < tf) {
    if (b.flow == InspiratoryFlow::Decelerating) {
      // Pressure control: V = Vt·(1 − e^(−s/τi)) / (1 − e^(−tf/τi)), Vt exactly at tf.
      const double taui = b.insp_tau_s > 0 ? b.insp_tau_s : b.tau_s;
      return b.vt_ml * (std::expm1(-s / taui) / std::expm1(-tf / taui));
    }
    const double x = s / tf;
    return b.flow == InspiratoryFlow::Constant ? b.vt_ml * x
                                               : b.vt_ml * 0.5 * (1 - std::cos(kPi * x));
  }
  if (s < b.ti_s) return b.vt_ml;  // end-inspiratory pause: the plateau
  if (b.expiration == Expiration::HalfCosine)
    return b.vt_ml * 0.5 * (1 + std::cos(kPi * (s - b.ti_s) / b.te_s));
  // Passive expiration, shifted and scaled so it meets the baseline exactly
  // at the end of the breath: peak-to-trough is vt_ml.
  const double e = s - b.ti_s;
  const double tail = passive_remaining(b.te_s, b.tau_s, b.brake_s);
  return b.vt_ml * (passive_remaining(e, b.tau_s, b.brake_s) - tail) / (1 - tail);
}
}  // namespace

BreathingCurve::BreathingCurve(std::vector<Breath> breaths) : breaths_(std::move(breaths)) {
  std::sort(breaths_.begin(), breaths_.end(),
            [](const Breath& a, const Breath& b) { return a.t_start_s < b.t_start_s; });
  for (size_t i = 0; i < breaths_.size(); ++i) {
    const Breath& b = breaths_[i];
    if (!(b.ti_s > 0 && b.te_s > 0 && b.tau_s > 0 && b.vt_ml >= 0))
      throw Error("breathing curve: breath " + std::to_string(i) + " has non-positive timing");
    if (!(b.brake_s >= 0 && b.brake_s < b.te_s))
      throw Error("breathing curve: breath " + std::to_string(i) +
                  " needs 0 ≤ brake < its expiratory time");
    if (!(b.pause_s >= 0 && b.pause_s < b.ti_s && b.insp_tau_s >= 0))
      throw Error("breathing curve: breath " + std::to_string(i) +
                  " needs 0 ≤ pause < IT and a non-negative inspiratory time constant");
    if (i > 0 && b.t_start_s < breaths_[i - 1].t_end_s() - 1e-9)
      throw Error("breathing curve: breath " + std::to_string(i) + " overlaps the previous one");
  }
}

BreathingCurve BreathingCurve::ventilator(const VentilatorSettings& s, double duration_s,
                                          double phase_s) {
  if (!(s.rr_bpm > 0 && s.it_s > 0 && s.it_s < 60.0 / s.rr_bpm))
    throw Error("ventilator: need 0 < IT < 60/RR");
  if (!(s.pause_s >= 0 && s.pause_s < s.it_s))
    throw Error("ventilator: need 0 ≤ pause < IT (the pause is part of IT)");
  if (!(s.insp_tau_s >= 0))
    throw Error("ventilator: the inspiratory time constant must not be negative");
  const double period = 60.0 / s.rr_bpm;
  const InspiratoryFlow flow = s.mode == VentilationMode::PressureControl
                                   ? InspiratoryFlow::Decelerating
                                   : InspiratoryFlow::Constant;
  const double insp_tau = s.insp_tau_s > 0 ? s.insp_tau_s : s.tau_s;
  std::vector<Breath> breaths;
  for (double t = -phase_s; t < duration_s + period; t += period) {
    breaths.push_back({t, s.it_s, period - s.it_s, s.vt_ml, s.tau_s, flow, s.pause_s, insp_tau});
  }
  return BreathingCurve(std::move(breaths));
}

BreathingCurve BreathingCurve::spontaneous(const SpontaneousSettings& s, double duration_s,
                                           uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0, 1);
  auto varied = [&](double mean, double cv, double lo, double hi) {
    return std::clamp(mean * (1 + cv * n01(rng)), mean * lo, mean * hi);
  };
  const double mean_period = 60.0 / s.rr_bpm;
  std::vector<Breath> breaths;
  double t = -mean_period * std::uniform_real_distribution<double>(0, 1)(rng);
  while (t < duration_s + mean_period) {
    bool in_apnea = false;
    for (const Apnea& a : s.apneas) {
      if (t + mean_period > a.start_s && t < a.start_s + a.duration_s) {
        t = std::max(t, a.start_s + a.duration_s);
        in_apnea = true;
      }
    }
    if (in_apnea) continue;
    const double period = varied(mean_period, s.rr_cv, 0.6, 1.6);
    const double ti = std::min(varied(s.it_s, s.it_cv, 0.6, 1.5), 0.6 * period);
    const double vt = varied(s.vt_ml, s.vt_cv, 0.4, 1.8);
    breaths.push_back({t, ti, period - ti, vt, s.tau_s, InspiratoryFlow::HalfSine, 0, 0,
                       s.expiration, std::min(s.brake_s, 0.5 * (period - ti))});
    t += period;
  }
  return BreathingCurve(std::move(breaths));
}

double true_rate_bpm(const std::vector<Breath>& breaths, double first_s, double last_s) {
  double first = 0, last = 0;
  int n = 0;
  for (const Breath& b : breaths)
    if (b.t_start_s >= first_s && b.t_end_s() <= last_s) {
      if (n++ == 0) first = b.t_peak_s();
      last = b.t_peak_s();
    }
  return n > 1 ? 60.0 * (n - 1) / (last - first) : 0.0;
}

double BreathingCurve::volume_ml(double t_s) const {
  auto it = std::upper_bound(breaths_.begin(), breaths_.end(), t_s,
                             [](double t, const Breath& b) { return t < b.t_start_s; });
  if (it == breaths_.begin()) return 0;
  return breath_volume(*std::prev(it), t_s);
}

}  // namespace breathcam::sim
