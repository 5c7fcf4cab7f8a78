#include "app/breath_summary.h"

#include <cmath>
#include <cstdio>
#include <optional>

namespace breathcam::app {

double rate_hz(const std::vector<VolumeSample>& c) {
  if (c.size() < 2) return 0.0;
  const double span = c.back().t_s - c.front().t_s;
  return span > 0 ? (c.size() - 1) / span : 0.0;
}

void print_breath_summary(const BreathSummary& breaths,
                          const std::vector<std::string>& stage_warnings) {
  // "RR  12.34 ± 0.56 /min": the SD left out where it is unknown (a spectral rate).
  auto show = [](const char* name, const std::optional<double>& v, const std::optional<double>& sd,
                 const char* unit, const char* f, const char* note = "") {
    if (!v) return std::printf("%-3s n/a\n", name), void();
    std::printf("%-3s ", name);
    std::printf(f, *v);
    if (sd) std::printf(" ± "), std::printf(f, *sd);
    std::printf(" %s%s\n", unit, note);
  };
  std::printf("%zu breaths (noise %.2f mL rms a sample), quality %.2f\n", breaths.breaths.size(),
              breaths.noise_ml, breaths.quality);
  show("RR", breaths.rr_bpm, breaths.rr_sd_bpm, "/min", "%.2f",
       breaths.rr_source == "spectrum" ? " (from the spectrum)" : "");
  show("Vt", breaths.vt_ml, breaths.vt_sd_ml, "mL", "%.2f");
  show("IT", breaths.it_s, breaths.it_sd_s, "s", "%.3f");
  show("Te", breaths.te_s, breaths.te_sd_s, "s", "%.3f");
  if (breaths.ie_ratio && *breaths.ie_ratio > 0)
    std::printf("I:E 1:%.2f\n", 1 / *breaths.ie_ratio);
  else
    std::printf("I:E n/a\n");
  show("MV", breaths.minute_volume_l_min, std::nullopt, "L/min", "%.2f");
  for (const auto& w : stage_warnings) std::printf("warning: %s\n", w.c_str());
  for (const auto& w : breaths.warnings) std::printf("warning: %s\n", w.c_str());
}

void print_tidal_flow_summary(const std::vector<BreathFlow>& flows) {
  const TidalFlowSummary t = summarise_tidal_flow(flows);
  if (t.breaths == 0) return;
  std::printf("tidal flow: tPTEF/tE %.2f ± %.2f, VPTEF/VE %.2f ± %.2f over %d breaths\n",
              t.tptef_te.value_or(0), t.tptef_te_sd.value_or(0), t.vptef_ve.value_or(0),
              t.vptef_ve_sd.value_or(0), t.breaths);
}

void print_regional_summary(const RegionalSummary& g) {
  const auto mean_sd = [](const std::optional<double>& m, const std::optional<double>& sd,
                          const char* unit) {
    if (!m) return std::string("n/a");
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.0f ± %.0f%s", *m, sd.value_or(0), unit);
    return std::string(buf);
  };
  std::printf(
      "regions: thorax %s of Vt, left %s; thoraco-abdominal phase %s (breaths: %d synchronous, "
      "%d asynchronous, %d paradoxical)\n",
      mean_sd(g.thorax_share_pct, g.thorax_share_sd_pct, " %").c_str(),
      mean_sd(g.left_share_pct, g.left_share_sd_pct, " %").c_str(),
      mean_sd(g.taa_deg, g.taa_sd_deg, "°").c_str(), g.synchronous, g.asynchronous, g.paradoxical);
  const auto lag = [](const std::optional<double>& d) {
    if (!d) return std::string("n/a");
    char buf[24];
    const long r = std::lround(*d);  // no "-0°"
    std::snprintf(buf, sizeof buf, r == 0 ? "0°" : "%+ld°", r);
    return std::string(buf);
  };
  std::printf("regions' lag behind the whole breath: thorax %s, abdomen %s",
              lag(g.thorax_lag_deg).c_str(), lag(g.abdomen_lag_deg).c_str());
  if (g.left_lag_deg || g.right_lag_deg)
    std::printf(", left %s, right %s", lag(g.left_lag_deg).c_str(), lag(g.right_lag_deg).c_str());
  std::printf("\n");
  for (const std::string& w : g.warnings) std::printf("warning: %s\n", w.c_str());
}

}  // namespace breathcam::app
