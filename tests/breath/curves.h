#pragma once
// Synthetic volume curves for the breath tests: the simulator's breathing
// models sampled like a camera, with seeded noise.
#include <random>
#include <vector>

#include "io/types.h"
#include "sim/breathing.h"

namespace breathcam::test {

/// The curve sampled at `fps` from t0 on a 1000 mL baseline, with seeded
/// Gaussian noise (σ noise_ml) and a linear drift.
inline std::vector<VolumeSample> sample(const sim::BreathingCurve& c, double duration, double fps,
                                        double noise_ml, unsigned seed, double t0 = 0.013,
                                        double drift_ml_s = 0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, noise_ml);
  std::vector<VolumeSample> out;
  for (double t = t0; t < duration; t += 1 / fps)
    out.push_back({t, 1000 + c.volume_ml(t) + drift_ml_s * t + (noise_ml > 0 ? g(rng) : 0)});
  return out;
}

/// Ventilator breaths over [0, duration_s]; the first starts at −phase_s.
inline sim::BreathingCurve ventilator(double vt, double rr, double it, double tau, double phase_s,
                                      double duration_s = 62) {
  sim::VentilatorSettings v;
  v.vt_ml = vt;
  v.rr_bpm = rr;
  v.it_s = it;
  v.tau_s = tau;
  return sim::BreathingCurve::ventilator(v, duration_s, phase_s);
}

}  // namespace breathcam::test
