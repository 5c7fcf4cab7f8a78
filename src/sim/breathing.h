#pragma once
/// Prescribed volume-time curves of the simulated patient: a ventilator in volume
/// or pressure control, or spontaneous breathing with breath-to-breath variation and apnea.
#include <cstdint>
#include <vector>

namespace breathcam::sim {

enum class InspiratoryFlow {
  Constant,  ///< ventilator, volume control: square flow, linear volume rise
  HalfSine,  ///< spontaneous: sinusoidal flow, volume rises as (1 − cos)/2
  /// ventilator, pressure control: flow decays as e^(−t/τi), volume rises as
  /// Vt·(1 − e^(−t/τi)) / (1 − e^(−Tflow/τi)), reaching Vt exactly at the end of the flow
  Decelerating,
};

/// How a breath's volume returns to the baseline.
enum class Expiration {
  Passive,     ///< the lung emptying through its resistance: exponential, τ = R·C, fastest first
  HalfCosine,  ///< flow rising from and falling to zero (braked expiration, a crank-driven phantom)
};

enum class VentilationMode {
  VolumeControl,    ///< constant inspiratory flow (InspiratoryFlow::Constant)
  PressureControl,  ///< decelerating inspiratory flow (InspiratoryFlow::Decelerating)
};

/// One breath: inspiratory flow over ti_s − pause_s up to vt_ml, an end-inspiratory
/// pause (no flow, volume held at vt_ml) for pause_s, then expiration over te_s
/// back to the baseline (exactly): passive, or a half cosine over the whole te_s. ti_s is the whole
/// inspiratory time, pause included, as a ventilator's set IT; the volume first reaches its peak at
/// t_peak_s() = t_start_s + ti_s − pause_s and stays there until t_start_s + ti_s.
struct Breath {
  double t_start_s = 0;
  double ti_s = 0;
  double te_s = 0;
  double vt_ml = 0;
  double tau_s = 0.3;  ///< expiratory time constant (R·C of the lung)
  InspiratoryFlow flow = InspiratoryFlow::Constant;
  double pause_s = 0;     ///< end-inspiratory pause, part of ti_s; 0 ≤ pause_s < ti_s
  double insp_tau_s = 0;  ///< Decelerating: inspiratory time constant τi; 0: same as tau_s
  Expiration expiration = Expiration::Passive;
  /// Passive expiration only: the inspiratory muscles' pressure released
  /// linearly over brake_s instead of at once (post-inspiratory braking, as in
  /// quiet spontaneous breathing), so that the expiratory flow rises from zero
  /// to its peak at brake_s, then decays with tau_s; 0 ≤ brake_s < te_s.
  double brake_s = 0;
  /// When the volume first reaches vt_ml: the end of the inspiratory flow.
  double t_peak_s() const { return t_start_s + (ti_s - pause_s); }
  /// How long the inspiratory flow lasts (ti_s without the pause).
  double flow_s() const { return ti_s - pause_s; }
  double t_end_s() const { return t_start_s + ti_s + te_s; }
};

struct VentilatorSettings {
  double vt_ml = 500;  ///< set tidal volume
  double rr_bpm = 20;  ///< set rate
  double it_s = 0.9;   ///< set inspiratory time, the end-inspiratory pause included
  double tau_s = 0.4;  ///< expiratory time constant of the (test) lung
  VentilationMode mode = VentilationMode::VolumeControl;
  double insp_tau_s = 0;  ///< pressure control: inspiratory time constant τi; 0: same as tau_s
  double pause_s = 0;     ///< end-inspiratory pause within it_s (either mode); 0 ≤ pause_s < it_s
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
  double tau_s = 0.2;         ///< expiratory time constant (Passive)
  std::vector<Apnea> apneas;  ///< pauses with no breathing
  /// Passive, or HalfCosine: with rr_cv = it_cv = vt_cv = 0 a sinusoidal
  /// phantom (a crank-driven bellows), with variation a braked expiration.
  Expiration expiration = Expiration::Passive;
  /// Passive: the muscles' release time, each breath's Breath::brake_s (at
  /// most half its expiratory time); 0: released at once.
  double brake_s = 0;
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

/// The true rate as eq. 4 counts it, /min: 60 (n − 1) / (last peak − first
/// peak) over the n breaths complete within [first_s, last_s] (start ≥ first_s,
/// end ≤ last_s); 0 with fewer than two. breaths: in time order.
double true_rate_bpm(const std::vector<Breath>& breaths, double first_s, double last_s);

}  // namespace breathcam::sim
