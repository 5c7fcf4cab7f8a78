#include "app/regions_table.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "app/pipeline.h"
#include "app/table2.h"
#include "io/volume_csv.h"

namespace breathcam::app {

std::optional<RegionalSummary> regional_figures_of_csv(const std::string& path) {
  if (!std::filesystem::exists(path)) return std::nullopt;
  std::vector<std::string> notes;  // a column without its partner: left out
  const RegionalCurves c = read_regional_curves(path, notes);
  if (c.thorax_ml.empty()) return std::nullopt;
  const std::vector<VolumeSample> curve = read_volume_curve(path);
  return analyse_regions(curve, c, analyse_breaths(curve));
}

namespace {

// "measured / truth", either part "n/a" when absent.
std::string pair_cell(const std::optional<RegionalSummary>& m,
                      const std::optional<RegionalSummary>& t,
                      std::optional<double> RegionalSummary::*field, const char* f) {
  auto one = [&](const std::optional<RegionalSummary>& s) {
    if (!s || !((*s).*field)) return std::string("n/a");
    const double v = std::round(*((*s).*field) * 10) / 10;
    return num(f, v == 0 ? 0.0 : v);  // no "-0.0"
  };
  return one(m) + " / " + (t ? one(t) : std::string("-"));
}

}  // namespace

void print_regions_table(const std::string& title, const std::vector<RegionsRow>& rows) {
  bool any = false;
  for (const RegionsRow& r : rows) any = any || r.measured;
  if (!any) return;
  std::printf(
      "\n%s — regions: breathcam / truth (\"-\": no true regional curves); shares %% of Vt, "
      "angles °\n",
      title.c_str());
  std::printf("%-8s | %15s | %15s | %15s | %15s | %s\n", "session", "thorax %", "left %", "TAA",
              "abdomen lag", "breaths sync/async/parad");
  for (const RegionsRow& r : rows) {
    if (!r.measured) {
      std::printf("%-8s | no regions\n", r.name.c_str());
      continue;
    }
    const RegionalSummary& m = *r.measured;
    std::printf("%-8s | %15s | %15s | %15s | %15s | %d/%d/%d\n", r.name.c_str(),
                pair_cell(r.measured, r.truth, &RegionalSummary::thorax_share_pct, "%.1f").c_str(),
                pair_cell(r.measured, r.truth, &RegionalSummary::left_share_pct, "%.1f").c_str(),
                pair_cell(r.measured, r.truth, &RegionalSummary::taa_deg, "%.1f").c_str(),
                pair_cell(r.measured, r.truth, &RegionalSummary::abdomen_lag_deg, "%+.1f").c_str(),
                m.synchronous, m.asynchronous, m.paradoxical);
  }
}

}  // namespace breathcam::app
