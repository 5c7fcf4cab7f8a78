#include "breath/breath_monitor.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "breath/detail/format.h"
#include "io/detail/median.h"
#include "io/error.h"

namespace breathcam {

namespace {

using detail::fmt;
using detail::median;

// First sample at or after t.
std::vector<VolumeSample>::const_iterator at_or_after(const std::vector<VolumeSample>& c,
                                                      double t) {
  return std::lower_bound(c.begin(), c.end(), t,
                          [](const VolumeSample& s, double x) { return s.t_s < x; });
}

}  // namespace

const char* to_string(MonitorEvent::Kind kind) {
  switch (kind) {
    case MonitorEvent::Kind::Breath:
      return "breath";
    case MonitorEvent::Kind::AlarmRaised:
      return "alarm_raised";
    case MonitorEvent::Kind::AlarmCleared:
      return "alarm_cleared";
    case MonitorEvent::Kind::Warning:
      return "warning";
  }
  return "?";
}

BreathMonitor::BreathMonitor(BreathMonitorOptions options) : o_(std::move(options)) {}

BreathSummary BreathMonitor::summary() const {
  return analyse_breaths(curve_, o_.breath);
}

std::vector<std::string> BreathMonitor::active_alarms() const {
  return alarms_;
}

bool BreathMonitor::is_active(const std::string& alarm) const {
  return std::find(alarms_.begin(), alarms_.end(), alarm) != alarms_.end();
}

namespace {
MonitorEvent alarm_event(MonitorEvent::Kind kind, const std::string& alarm, double t,
                         const std::string& message, const RollingFigures& figures) {
  MonitorEvent e;
  e.kind = kind;
  e.t_s = t;
  e.alarm = alarm;
  e.message = message;
  e.figures = figures;
  return e;
}
}  // namespace

void BreathMonitor::raise(const std::string& alarm, double t, const std::string& message,
                          std::vector<MonitorEvent>& out) {
  if (is_active(alarm)) return;
  alarms_.push_back(alarm);
  out.push_back(alarm_event(MonitorEvent::Kind::AlarmRaised, alarm, t, message, figures_));
}

void BreathMonitor::clear(const std::string& alarm, double t, const std::string& message,
                          std::vector<MonitorEvent>& out) {
  const auto it = std::find(alarms_.begin(), alarms_.end(), alarm);
  if (it == alarms_.end()) return;
  alarms_.erase(it);
  out.push_back(alarm_event(MonitorEvent::Kind::AlarmCleared, alarm, t, message, figures_));
}

std::vector<MonitorEvent> BreathMonitor::push(const VolumeSample& s) {
  std::vector<MonitorEvent> out;
  if (!std::isfinite(s.t_s) || !std::isfinite(s.volume_ml)) return out;
  if (!curve_.empty() && !(s.t_s > curve_.back().t_s)) return out;  // duplicate or late
  if (curve_.empty()) next_analysis_ = s.t_s + o_.analysis_every_s;
  curve_.push_back(s);
  t_ = s.t_s;
  // The torso gone from the ROI (the patient left, or was moved out of it):
  // the volume falls towards the bare mattress and stays there.
  if (level_ > 0 && s.volume_ml < o_.empty_fraction * level_) {
    if (empty_since_ < 0) empty_since_ = s.t_s;
  } else if (level_ > 0 && s.volume_ml > 0.5 * (1 + o_.empty_fraction) * level_) {
    empty_since_ = -1;
  }
  const bool empty = empty_since_ >= 0 && s.t_s - empty_since_ >= o_.signal_lost_s;
  // After a loss the apnea timer restarts: nothing is known of the gap.
  const bool was_lost = is_active("signal_lost");
  if (empty) {
    raise("signal_lost", s.t_s,
          fmt("the volume fell to %.0f mL from %.0f mL: nothing in the ROI (has the patient "
              "left it?)",
              s.volume_ml, level_),
          out);
  } else if (empty_since_ < 0) {
    if (was_lost ||
        (curve_.size() >= 2 && s.t_s - curve_[curve_.size() - 2].t_s > o_.signal_lost_s))
      signal_back_ = s.t_s;
    clear("signal_lost", s.t_s, "volume samples from the torso again", out);
  }

  // Motion: the curve's range over the last motion_window_s against what a
  // breath can do. Until three breaths are known there is no scale to judge by.
  const double limit = recent_vt_ml_ > 0 ? o_.motion_factor * recent_vt_ml_
                                         : std::numeric_limits<double>::infinity();
  double lo = s.volume_ml, hi = s.volume_ml;
  for (auto it = at_or_after(curve_, s.t_s - o_.motion_window_s); it != curve_.end(); ++it)
    lo = std::min(lo, it->volume_ml), hi = std::max(hi, it->volume_ml);
  if (hi - lo > limit) {
    if (!motion_.empty() && motion_.back().second >= s.t_s - o_.motion_window_s)
      motion_.back().second = s.t_s;
    else
      motion_.push_back({s.t_s - o_.motion_window_s, s.t_s});
    last_motion_ = s.t_s;
    raise("motion", s.t_s,
          fmt("the volume moved %.0f mL within %.1f s: motion, not breathing", hi - lo,
              o_.motion_window_s),
          out);
  } else if (s.t_s - last_motion_ > o_.motion_hold_s) {
    clear("motion", s.t_s, fmt("no motion for %.0f s", o_.motion_hold_s), out);
  }

  if (s.t_s >= next_analysis_) {
    analyse(out, false);
    next_analysis_ = s.t_s + o_.analysis_every_s;
  }
  check_timers(s.t_s, out);
  return out;
}

std::vector<MonitorEvent> BreathMonitor::tick(double t) {
  std::vector<MonitorEvent> out;
  if (t > t_) t_ = t;
  check_timers(t_, out);
  return out;
}

std::vector<MonitorEvent> BreathMonitor::set_alarm(const std::string& alarm, bool active, double t,
                                                   const std::string& message) {
  std::vector<MonitorEvent> out;
  if (active)
    raise(alarm, t, message, out);
  else
    clear(alarm, t, message, out);
  return out;
}

std::vector<MonitorEvent> BreathMonitor::finish() {
  std::vector<MonitorEvent> out;
  analyse(out, true);
  return out;
}

void BreathMonitor::check_timers(double t, std::vector<MonitorEvent>& out) {
  if (curve_.empty()) return;
  if (t - curve_.back().t_s > o_.signal_lost_s)
    raise("signal_lost", t, fmt("no volume sample for %.1f s", t - curve_.back().t_s), out);
  const bool lost = is_active("signal_lost");
  const double since =
      std::max(breaths_.empty() ? curve_.front().t_s : breaths_.back().t_end_s, signal_back_);
  if (!lost && t - since > o_.apnea_s)
    raise("apnea", t, fmt("no breath for %.1f s (since t = %.1f s)", t - since, since), out);
}

BreathOptions BreathMonitor::live_options() const {
  BreathOptions live = o_.breath;
  live.fit.enabled = false;
  // Not the drift test: a 30 s window's fitted background is loose (a pause
  // and the breaths after it spread their power broadly), and with the test
  // a breathing chest-depth curve at 1 m raised a false apnea alarm (1 of 10)
  // while curves of drift alone were alarmed no more often (7 of 10, 6
  // without): docs/breath.md, "Drift alone".
  live.max_coloured_false_alarm = 1;
  return live;
}

BreathSummary BreathMonitor::analyse_recent(double span_s) const {
  if (curve_.empty()) return analyse_breaths({}, live_options());
  const auto first = at_or_after(curve_, curve_.back().t_s - span_s);
  return analyse_breaths(std::vector<VolumeSample>(first, curve_.cend()), live_options());
}

void BreathMonitor::analyse(std::vector<MonitorEvent>& out, bool final) {
  if (curve_.size() < 8) return;
  const double now = curve_.back().t_s;
  const auto first = at_or_after(curve_, now - o_.analysis_span_s);
  const std::vector<VolumeSample> recent(first, curve_.cend());
  if (recent.size() < 8) return;
  const BreathSummary r = analyse_breaths(recent, live_options());
  std::vector<double> periods;
  for (size_t k = 1; k < r.breaths.size(); ++k)
    periods.push_back(r.breaths[k].t_peak_s - r.breaths[k - 1].t_peak_s);
  const double period = periods.empty() ? 2.0 : typical_breath_period(periods);
  for (size_t k = 0; k < r.breaths.size(); ++k) {
    const BreathEvent& b = r.breaths[k];
    // Seen already: re-analysed windows may place a peak a little differently
    // (their smoothing follows each window's rate and noise), never by as
    // much as the detection's minimum breath separation.
    if (b.t_peak_s <= seen_peak_ + o_.breath.min_separation_cycles * period) continue;
    // Its end trough is final once the next breath follows it, or once the
    // curve has stayed on the baseline for a period (the last breath before a
    // pause); until then more samples may move it.
    if (!final && k + 1 == r.breaths.size() && now - b.t_end_s < 0.6 * period) break;
    // A window that is mostly a pause lowers the detection threshold to its
    // noise; whole recordings hold breaths to 0.4 × the median amplitude, so
    // live ones are held to a share of the recent breaths.
    if (b.vt_ml < o_.breath.min_prominence_fraction * recent_vt_ml_) {
      seen_peak_ = b.t_peak_s;
      continue;
    }
    bool moved = false;
    for (const auto& [a, z] : motion_) moved = moved || (b.t_start_s < z + 1 && b.t_end_s > a - 1);
    if (moved) {
      MonitorEvent e;
      e.kind = MonitorEvent::Kind::Warning;
      e.t_s = b.t_peak_s;
      e.message =
          fmt("breath at t = %.1f s not counted: motion artefact (%.1f mL)", b.t_peak_s, b.vt_ml);
      out.push_back(e);
      seen_peak_ = b.t_peak_s;
      continue;
    }
    seen_peak_ = b.t_peak_s;
    breaths_.push_back(b);
    update_figures();
    if (breaths_.size() >= 3) {
      std::vector<double> vts;
      for (size_t j = breaths_.size() > 20 ? breaths_.size() - 20 : 0; j < breaths_.size(); ++j)
        vts.push_back(breaths_[j].vt_ml);
      recent_vt_ml_ = median(vts);
    }
    // The torso's level: the median volume of the recent curve, once a torso
    // is clearly there (far above a breath's size).
    std::vector<double> v;
    for (auto it = at_or_after(curve_, now - 10); it != curve_.end(); ++it)
      v.push_back(it->volume_ml);
    const double level = median(v);
    if (level > 5 * b.vt_ml) level_ = level;
    MonitorEvent e;
    e.kind = MonitorEvent::Kind::Breath;
    e.t_s = b.t_end_s;
    e.breath = b;
    e.regional = last_regional_;
    e.figures = figures_;
    out.push_back(e);
    clear("apnea", now, fmt("breathing again from t = %.1f s", b.t_start_s), out);
  }
}

void BreathMonitor::update_figures() {
  RollingFigures f;
  if (breaths_.empty()) {
    figures_ = f;
    return;
  }
  const double from = breaths_.back().t_peak_s - o_.window_s;
  std::vector<const BreathEvent*> w;
  for (const auto& b : breaths_)
    if (b.t_peak_s >= from) w.push_back(&b);
  f.breaths = static_cast<int>(w.size());
  double vt = 0, it = 0, te = 0;
  for (const auto* b : w)
    vt += b->vt_ml / w.size(), it += b->it_s / w.size(), te += b->te_s / w.size();
  f.vt_ml = vt;
  f.it_s = it;
  f.te_s = te;
  if (te > 0) f.ie_ratio = it / te;
  if (w.size() >= 2) f.rr_bpm = 60 * (w.size() - 1) / (w.back()->t_peak_s - w.front()->t_peak_s);
  if (f.rr_bpm) f.minute_volume_l_min = vt * *f.rr_bpm / 1000;
  const BreathEvent& last = breaths_.back();
  f.last_vt_ml = last.vt_ml;
  f.last_it_s = last.it_s;
  if (breaths_.size() >= 2)
    f.last_rr_bpm = 60 / (last.t_peak_s - breaths_[breaths_.size() - 2].t_peak_s);
  regional_figures(w, f);
  figures_ = f;
}

void BreathMonitor::add_regions(const std::vector<VolumeSample>& samples, const RegionalCurves& r) {
  const bool sides = !r.left_ml.empty() || !r.right_ml.empty();
  for (const std::vector<double>* c : {&r.thorax_ml, &r.abdomen_ml})
    if (c->size() != samples.size())
      fail("live regional curves", std::to_string(c->size()) + " values for " +
                                       std::to_string(samples.size()) + " samples");
  if (sides && (r.left_ml.size() != samples.size() || r.right_ml.size() != samples.size()))
    fail("live regional curves", "left and right need one value a sample each");
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!region_curve_.empty() && !(samples[i].t_s > region_curve_.back().t_s)) continue;
    region_curve_.push_back(samples[i]);
    regions_.thorax_ml.push_back(r.thorax_ml[i]);
    regions_.abdomen_ml.push_back(r.abdomen_ml[i]);
    if (sides) regions_.left_ml.push_back(r.left_ml[i]), regions_.right_ml.push_back(r.right_ml[i]);
  }
}

void BreathMonitor::regional_figures(const std::vector<const BreathEvent*>& window,
                                     RollingFigures& f) {
  last_regional_.reset();
  if (region_curve_.size() < 8) return;
  // The window's breaths the regional curves cover (with a margin for the
  // levels' local fits), and the stretch of the curves around them.
  const double margin = 0.5;
  BreathSummary covered;
  for (const BreathEvent* b : window)
    if (b->t_start_s - margin >= region_curve_.front().t_s &&
        b->t_end_s + margin <= region_curve_.back().t_s)
      covered.breaths.push_back(*b);
  if (covered.breaths.empty()) return;
  const auto a = at_or_after(region_curve_, covered.breaths.front().t_start_s - margin);
  const auto z = at_or_after(region_curve_, covered.breaths.back().t_end_s + margin);
  const size_t i0 = a - region_curve_.begin(), i1 = z - region_curve_.begin();
  const std::vector<VolumeSample> curve(a, z);
  auto part = [&](const std::vector<double>& v) {
    return v.empty() ? v : std::vector<double>(v.begin() + i0, v.begin() + i1);
  };
  const RegionalCurves seg{part(regions_.thorax_ml), part(regions_.abdomen_ml),
                           part(regions_.left_ml), part(regions_.right_ml)};
  const RegionalSummary g = analyse_regions(curve, seg, covered, o_.regions);
  f.thorax_share_pct = g.thorax_share_pct;
  f.left_share_pct = g.left_share_pct;
  f.taa_deg = g.taa_deg;
  if (g.taa_deg) f.phase_relation = phase_relation(*g.taa_deg, o_.regions.phase);
  if (window.back()->t_peak_s == covered.breaths.back().t_peak_s)
    last_regional_ = g.breaths.back();  // the newest breath is covered
}

}  // namespace breathcam
