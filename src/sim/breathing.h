#pragma once
/// Prescribed volume-time curves of the simulated patient: a volume-controlled
/// ventilator, or spontaneous breathing with breath-to-breath variation and apnea.
#include <cstdint>
#include <vector>

namespace breathcam::sim {

enum class InspiratoryFlow {
  Constant,  ///< ventilator, volume control: square flow, linear volume rise
  HalfSine,  ///< spontaneous: sinusoidal flow, volume rises as (1 − cos)/2
};

/// One breath: inspiration over ti_s to vt_ml, then passive expiration over
/// te_s back to the baseline (exactly). Peak at t_start_s + ti_s.
struct Breath {
  double t_start_s = 0;
  double ti_s = 0;
  double te_s = 0;
  double vt_ml = 0;
  double tau_s = 0.3;  ///< expiratory time constant (R·C of the lung)
  InspiratoryFlow flow = InspiratoryFlow::Constant;
  double t_peak_s() const { return t_start_s + ti_s; }
  double t_end_s() const { return t_start_s + ti_s + te_s; }
};

struct VentilatorSettings {
  double vt_ml = 500;  ///< set tidal volume
  double rr_bpm = 20;  ///< set rate
  double it_s = 0.9;   ///< set inspiratory time
  double tau_s = 0.4;  ///< expiratory time constant of the (test) lung
};

struct Apnea {
  double start_s = 0;
  double duration_s = 0;
};

struct SpontaneousSettings {
  double rr_bpm = 40;         ///< mean rate
  double rr_cv = 0.10;        ///< breath-to-breath coefficient of variation of the period
  double vt_ml = 30;          ///< mean tidal volume
  double vt_cv = 0.12;        ///< coefficient of variation of Vt
  double it_s = 0.5;          ///< mean inspiratory time
  double it_cv = 0.08;        ///< coefficient of variation of IT
  double tau_s = 0.2;         ///< expiratory time constant
  std::vector<Apnea> apneas;  ///< pauses with no breathing
};

/// Volume above the end-expiratory baseline as a function of time; ≥ 0.
class BreathingCurve {
 public:
  explicit BreathingCurve(std::vector<Breath> breaths);
  /// Ventilator breaths covering [0, duration_s]; the first starts at -phase_s.
  static BreathingCurve ventilator(const VentilatorSettings& s, double duration_s, double phase_s);
  /// Spontaneous breaths covering [0, duration_s], seeded.
  static BreathingCurve spontaneous(const SpontaneousSettings& s, double duration_s, uint64_t seed);

  /// mL above the baseline at time t (0 between breaths and outside them).
  double volume_ml(double t_s) const;
  const std::vector<Breath>& breaths() const { return breaths_; }

 private:
  std::vector<Breath> breaths_;  // sorted, non-overlapping
};

}  // namespace breathcam::sim
