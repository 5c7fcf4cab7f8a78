#include "report/monitor_event_json.h"

namespace breathcam {

using json = nlohmann::ordered_json;

json optional_json(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}

json rolling_figures_json(const RollingFigures& f) {
  return {{"rr_bpm", optional_json(f.rr_bpm)},
          {"vt_ml", optional_json(f.vt_ml)},
          {"it_s", optional_json(f.it_s)},
          {"te_s", optional_json(f.te_s)},
          {"ie_ratio", optional_json(f.ie_ratio)},
          {"minute_volume_l_min", optional_json(f.minute_volume_l_min)},
          {"breaths", f.breaths},
          {"last_rr_bpm", optional_json(f.last_rr_bpm)},
          {"last_vt_ml", optional_json(f.last_vt_ml)},
          {"last_it_s", optional_json(f.last_it_s)},
          {"thorax_share_pct", optional_json(f.thorax_share_pct)},
          {"left_share_pct", optional_json(f.left_share_pct)},
          {"taa_deg", optional_json(f.taa_deg)},
          {"phase_relation",
           f.phase_relation ? json(phase_relation_name(*f.phase_relation)) : json(nullptr)}};
}

json monitor_event_json(const MonitorEvent& e) {
  json j = {{"type", to_string(e.kind)}, {"t_s", e.t_s}};
  if (!e.alarm.empty()) j["alarm"] = e.alarm;
  if (!e.message.empty()) j["message"] = e.message;
  if (e.kind == MonitorEvent::Kind::Breath) {
    const BreathEvent& b = e.breath;
    j["breath"] = {{"t_start_s", b.t_start_s},
                   {"t_peak_s", b.t_peak_s},
                   {"t_end_s", b.t_end_s},
                   {"insp_ml", b.insp_ml},
                   {"exp_ml", b.exp_ml},
                   {"vt_ml", b.vt_ml},
                   {"it_s", b.it_s}};
    if (e.regional) {
      const RegionalBreath& r = *e.regional;
      json g = {{"thorax_ml", r.thorax_ml}, {"abdomen_ml", r.abdomen_ml}};
      if (r.left_ml) g["left_ml"] = *r.left_ml;
      if (r.right_ml) g["right_ml"] = *r.right_ml;
      g["taa_deg"] = optional_json(r.taa_deg);
      g["phase_relation"] = r.relation ? json(phase_relation_name(*r.relation)) : json(nullptr);
      j["breath"]["regions"] = g;
    }
  }
  j["figures"] = rolling_figures_json(e.figures);
  return j;
}

}  // namespace breathcam
