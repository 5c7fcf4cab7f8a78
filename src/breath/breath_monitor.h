#pragma once
/// Streaming breath analysis for live monitoring: volume samples in, events
/// out (breaths as they complete, alarms raised and cleared). Breaths come
/// from analyse_breaths() on the recent curve, so they follow the same
/// definitions as `process`; over a whole recording summary() is exactly
/// what `process` reports for the same curve.
#include <optional>
#include <string>
#include <vector>

#include "breath/breath_analysis.h"
#include "breath/regional_breaths.h"
#include "io/types.h"

namespace breathcam {

struct BreathMonitorOptions {
  double apnea_s = 20;             ///< no breath for longer than this raises the apnea alarm
  double window_s = 60;            ///< rolling figures over this much of the latest curve
  double analysis_span_s = 30;     ///< the recent curve re-analysed at each step, s
  double analysis_every_s = 0.25;  ///< re-analysis interval, s of stream time
  double signal_lost_s = 2;        ///< no volume sample for this long: the signal is lost
  /// …as when the volume stays under this share of the torso's level (its
  /// recent median) that long: nothing in the ROI.
  double empty_fraction = 0.5;
  /// A volume change within motion_window_s larger than this × the median of
  /// the last 20 breaths is motion, not breathing (judged once 3 are known).
  double motion_factor = 3;
  double motion_window_s = 0.5;
  double motion_hold_s = 5;  ///< the motion alarm clears after this long without motion
  /// The analysis: of the whole recording for summary(), as `process` makes
  /// it; of each window without its whole-breath fit (a minute at 30 fps
  /// takes most of a second to fit, and a window is analysed every
  /// analysis_every_s), so live breaths come from the local extremum fits.
  BreathOptions breath;
  /// The regional figures of the window (add_regions), as `process` makes them.
  RegionalOptions regions;
};

/// Figures over the latest window_s (eq. 4–10 on the breaths whose peaks lie
/// in it), and the latest breath's own.
struct RollingFigures {
  std::optional<double> rr_bpm, vt_ml, it_s;
  std::optional<double> te_s;                 ///< mean expiratory time
  std::optional<double> ie_ratio;             ///< mean IT ÷ mean Te
  std::optional<double> minute_volume_l_min;  ///< Vt × RR ÷ 1000
  std::optional<double> last_vt_ml, last_it_s;
  std::optional<double> last_rr_bpm;  ///< 60 / the last peak-to-peak interval
  int breaths = 0;                    ///< in the window
  /// With regional curves (BreathMonitor::add_regions), over the window's
  /// breaths that they cover: the thorax's and the patient's left side's
  /// share of Vt (%), the thoraco-abdominal phase angle (°, the breaths'
  /// signed angles averaged on the circle) and its label (thresholds of
  /// BreathMonitorOptions::regions.phase). Null without regional curves.
  std::optional<double> thorax_share_pct, left_share_pct, taa_deg;
  std::optional<PhaseRelation> phase_relation;
};

struct MonitorEvent {
  enum class Kind { Breath, AlarmRaised, AlarmCleared, Warning };
  Kind kind = Kind::Warning;
  double t_s = 0;       ///< stream time the event refers to
  std::string alarm;    ///< "apnea", "signal_lost", "motion" (alarms only)
  std::string message;  ///< human-readable
  BreathEvent breath;   ///< Kind::Breath
  /// Kind::Breath with regional curves: the breath's regional figures.
  std::optional<RegionalBreath> regional;
  RollingFigures figures;  ///< after this event
};
const char* to_string(MonitorEvent::Kind kind);

class BreathMonitor {
 public:
  explicit BreathMonitor(BreathMonitorOptions options = {});
  /// One volume sample (t_s increasing). Returns the events it caused.
  std::vector<MonitorEvent> push(const VolumeSample& sample);
  /// Stream time passes with no sample (a camera stopped, a gap): checks the
  /// signal-lost and apnea timers.
  std::vector<MonitorEvent> tick(double t_s);
  /// The regional volumes of samples pushed or about to be (the same t_s and
  /// whole volume; one value a sample in each of regions' curves, left and
  /// right both or neither), in time order; a sample not after the last
  /// given is skipped. They may come late: the live thorax–abdomen line is
  /// decided after the first minute, and its samples then come at once.
  /// From then on the rolling figures carry the window's regional figures
  /// and each breath event its own. Throws Error on curves of other lengths.
  void add_regions(const std::vector<VolumeSample>& samples, const RegionalCurves& regions);
  /// End of the stream: breaths still waiting for confirmation are emitted.
  std::vector<MonitorEvent> finish();
  /// An alarm the caller detects itself (e.g. "camera_lost" from the volume
  /// stage): raised when `active` turns true, cleared when it turns false.
  std::vector<MonitorEvent> set_alarm(const std::string& alarm, bool active, double t_s,
                                      const std::string& message);

  /// The whole curve so far, and its analysis by analyse_breaths(): what
  /// `process` reports for the same samples.
  const std::vector<VolumeSample>& curve() const { return curve_; }
  BreathSummary summary() const;
  /// The latest span_s of the curve analysed as the live windows are (no
  /// whole-breath fit): a report of its own for that stretch, with its
  /// quality, warnings and null figures (monitor --fhir-dir).
  BreathSummary analyse_recent(double span_s) const;
  const RollingFigures& figures() const { return figures_; }
  /// Alarms active now.
  std::vector<std::string> active_alarms() const;
  /// Breaths emitted so far.
  const std::vector<BreathEvent>& breaths() const { return breaths_; }

 private:
  BreathOptions live_options() const;
  void analyse(std::vector<MonitorEvent>& out, bool final);
  void check_timers(double t, std::vector<MonitorEvent>& out);
  void raise(const std::string& alarm, double t, const std::string& message,
             std::vector<MonitorEvent>& out);
  void clear(const std::string& alarm, double t, const std::string& message,
             std::vector<MonitorEvent>& out);
  void update_figures();
  /// The window's regional figures into f, and the latest breath's (last_regional_).
  void regional_figures(const std::vector<const BreathEvent*>& window, RollingFigures& f);
  bool is_active(const std::string& alarm) const;

  BreathMonitorOptions o_;
  std::vector<VolumeSample> curve_;
  std::vector<BreathEvent> breaths_;
  std::vector<std::pair<double, double>> motion_;  ///< intervals [t0, t1] of motion
  std::vector<std::string> alarms_;                ///< active
  RollingFigures figures_;
  std::optional<RegionalBreath> last_regional_;  ///< the latest breath's, from update_figures
  std::vector<VolumeSample> region_curve_;       ///< the samples add_regions gave
  RegionalCurves regions_;                       ///< their regional volumes
  double next_analysis_ = 0;
  double last_motion_ = -1e300;
  double recent_vt_ml_ = 0;      ///< median Vt of the last 20 breaths, once 3 are known; else 0
  double seen_peak_ = -1e300;    ///< latest breath emitted or rejected
  double signal_back_ = -1e300;  ///< when samples last came back after a loss
  double level_ = 0;             ///< the torso's volume level (median), mL; 0: not known
  double empty_since_ = -1;      ///< the volume under empty_fraction × level_ since then
  double t_ = 0;
};

}  // namespace breathcam
