#include "report/report_json.h"

#include <nlohmann/json.hpp>

#include <utility>

#include "io/text_file.h"

namespace breathcam {

namespace {
nlohmann::ordered_json maybe(const std::optional<double>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}
void add_regional_breath(const RegionalBreath& r, nlohmann::ordered_json& breath) {
  breath["thorax_ml"] = r.thorax_ml;
  breath["abdomen_ml"] = r.abdomen_ml;
  if (r.left_ml) breath["left_ml"] = *r.left_ml;
  if (r.right_ml) breath["right_ml"] = *r.right_ml;
  breath["taa_deg"] = maybe(r.taa_deg);
  breath["taa_lissajous_deg"] = maybe(r.lissajous_deg);
  breath["phase_relation"] = r.relation ? nlohmann::ordered_json(phase_relation_name(*r.relation))
                                        : nlohmann::ordered_json(nullptr);
  breath["thorax_lag_deg"] = maybe(r.thorax_lag_deg);
  breath["abdomen_lag_deg"] = maybe(r.abdomen_lag_deg);
  if (r.left_ml) breath["left_lag_deg"] = maybe(r.left_lag_deg);
  if (r.right_ml) breath["right_lag_deg"] = maybe(r.right_lag_deg);
}

nlohmann::ordered_json regions_json(const ReportContext::Regions& r) {
  const RegionalSummary& a = r.analysis;
  nlohmann::ordered_json j;
  if (r.geometry) {
    j["centre_m"] = {r.centre[0], r.centre[1]};
    j["head_toward"] = {r.head[0], r.head[1]};
    j["thorax_abdomen_line_m"] = r.line_m;
    j["line_from"] = r.line_from;
  }
  for (const auto& [key, value] : {std::pair{"thorax_share_pct", a.thorax_share_pct},
                                   {"thorax_share_sd_pct", a.thorax_share_sd_pct},
                                   {"left_share_pct", a.left_share_pct},
                                   {"left_share_sd_pct", a.left_share_sd_pct},
                                   {"taa_deg", a.taa_deg},
                                   {"taa_sd_deg", a.taa_sd_deg}})
    j[key] = maybe(value);
  j["taa_method"] = "cross-correlation";
  j["synchronous_breaths"] = a.synchronous;
  j["asynchronous_breaths"] = a.asynchronous;
  j["paradoxical_breaths"] = a.paradoxical;
  j["thorax_lag_deg"] = maybe(a.thorax_lag_deg);
  j["abdomen_lag_deg"] = maybe(a.abdomen_lag_deg);
  if (a.left_share_pct || a.left_lag_deg) {
    j["left_lag_deg"] = maybe(a.left_lag_deg);
    j["right_lag_deg"] = maybe(a.right_lag_deg);
  }
  return j;
}

nlohmann::ordered_json tidal_flow_json(const std::vector<BreathFlow>& flows) {
  const TidalFlowSummary t = summarise_tidal_flow(flows);
  nlohmann::ordered_json j;
  for (const auto& [key, value] : {std::pair{"tptef_te", t.tptef_te},
                                   {"tptef_te_sd", t.tptef_te_sd},
                                   {"vptef_ve", t.vptef_ve},
                                   {"vptef_ve_sd", t.vptef_ve_sd}})
    j[key] = maybe(value);
  j["breaths"] = t.breaths;
  return j;
}

}  // namespace

std::string report_json(const ReportContext& c, const BreathSummary& b) {
  nlohmann::ordered_json j;
  j["format"] = "breathcam-report";
  j["version"] = 1;
  j["session"] = c.session;
  j["method"] = c.method;
  j["cameras_used"] = c.cameras_used;
  j["duration_s"] = c.duration_s;
  j["volume_rate_hz"] = c.volume_rate_hz;
  j["rr_bpm"] = maybe(b.rr_bpm);
  j["rr_sd_bpm"] = maybe(b.rr_sd_bpm);
  j["vt_ml"] = maybe(b.vt_ml);
  j["vt_sd_ml"] = maybe(b.vt_sd_ml);
  j["it_s"] = maybe(b.it_s);
  j["it_sd_s"] = maybe(b.it_sd_s);
  // Spec §5.1, in its order.
  j["te_s"] = maybe(b.te_s);
  j["te_sd_s"] = maybe(b.te_sd_s);
  j["ie_ratio"] = maybe(b.ie_ratio);
  j["minute_volume_l_min"] = maybe(b.minute_volume_l_min);
  j["rr_source"] =
      b.rr_source.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(b.rr_source);
  j["quality"] = b.quality;
  j["breaths"] = nlohmann::ordered_json::array();
  for (size_t k = 0; k < b.breaths.size(); ++k) {
    const BreathEvent& e = b.breaths[k];
    nlohmann::ordered_json breath = {{"t_start_s", e.t_start_s}, {"t_peak_s", e.t_peak_s},
                                     {"t_end_s", e.t_end_s},     {"insp_ml", e.insp_ml},
                                     {"exp_ml", e.exp_ml},       {"vt_ml", e.vt_ml},
                                     {"it_s", e.it_s},           {"te_s", e.te_s}};
    // Spec §5.1: only breaths the whole-breath fit measured carry it.
    if (e.fit_rms_ml) breath["fit_rms_ml"] = *e.fit_rms_ml;
    if (k < c.flows.size()) {
      const BreathFlow& f = c.flows[k];
      for (const auto& [key, value] : {std::pair{"tptef_te", f.tptef_te},
                                       {"vptef_ve", f.vptef_ve},
                                       {"ptef_ml_s", f.ptef_ml_s},
                                       {"ptif_ml_s", f.ptif_ml_s}})
        if (value) breath[key] = *value;
    }
    if (c.regions && k < c.regions->analysis.breaths.size())
      add_regional_breath(c.regions->analysis.breaths[k], breath);
    j["breaths"].push_back(breath);
  }
  if (!c.flows.empty()) j["tidal_flow"] = tidal_flow_json(c.flows);
  if (c.regions) j["regions"] = regions_json(*c.regions);
  std::vector<std::string> warnings = c.warnings;
  warnings.insert(warnings.end(), b.warnings.begin(), b.warnings.end());
  if (c.regions)
    warnings.insert(warnings.end(), c.regions->analysis.warnings.begin(),
                    c.regions->analysis.warnings.end());
  j["warnings"] = warnings;
  return j.dump(1) + "\n";
}

void write_report_json(const std::string& path, const ReportContext& c, const BreathSummary& b) {
  write_text_file(path, report_json(c, b));
}

}  // namespace breathcam
