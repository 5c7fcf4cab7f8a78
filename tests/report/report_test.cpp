#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

#include "report/report_json.h"
#include "report/volume_plot.h"

namespace breathcam {
namespace {

BreathSummary two_breaths() {
  BreathSummary b;
  b.breaths = {{0.5, 1.4, 3.5, 500, 498, 499, 0.9, 2.1, std::nullopt},
               {3.5, 4.4, 6.5, 502, 500, 501, 0.9, 2.1, std::nullopt}};
  b.rr_bpm = 20;
  b.rr_sd_bpm = 0;
  b.vt_ml = 500;
  b.vt_sd_ml = 1;
  b.it_s = 0.9;
  b.it_sd_s = 0;
  return b;
}

TEST(ReportJson, FollowsTheSpec) {
  ReportContext c{"sessions/exp01", "heightfield", {"cam0", "cam1"}, 60, 30, {"cam1 stopped"}};
  BreathSummary b = two_breaths();
  b.rr_bpm.reset();  // not measurable: null, not a number
  b.rr_sd_bpm.reset();
  b.warnings = {"only one breath"};
  const auto j = nlohmann::json::parse(report_json(c, b));
  EXPECT_EQ(j["format"], "breathcam-report");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["session"], "sessions/exp01");
  EXPECT_EQ(j["cameras_used"].size(), 2u);
  EXPECT_TRUE(j["rr_bpm"].is_null());
  EXPECT_TRUE(j["rr_sd_bpm"].is_null());
  EXPECT_DOUBLE_EQ(j["vt_ml"].get<double>(), 500);
  ASSERT_EQ(j["breaths"].size(), 2u);
  for (const char* k : {"t_start_s", "t_peak_s", "t_end_s", "insp_ml", "exp_ml", "vt_ml", "it_s"})
    EXPECT_TRUE(j["breaths"][0].contains(k)) << k;
  EXPECT_DOUBLE_EQ(j["breaths"][1]["vt_ml"].get<double>(), 501);
  ASSERT_EQ(j["warnings"].size(), 2u);  // the volume stage's, then the analysis'
  EXPECT_EQ(j["warnings"][0], "cam1 stopped");
}

// Spec §5.1: the optional fields come after it_sd_s, in the spec's order;
// a figure that cannot be measured is null.
TEST(ReportJson, OptionalFieldsInTheSpecsOrder) {
  ReportContext c{"curve.csv", "curve", {}, 60, 15, {}};
  BreathSummary b = two_breaths();
  b.te_s = 2.1;
  b.te_sd_s = 0;
  b.ie_ratio = 0.9 / 2.1;
  b.minute_volume_l_min = 10;
  b.rr_source = "breaths";
  b.quality = 0.93;
  const auto j = nlohmann::ordered_json::parse(report_json(c, b));
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  const std::vector<std::string> order = {
      "it_sd_s",   "te_s",    "te_sd_s", "ie_ratio", "minute_volume_l_min",
      "rr_source", "quality", "breaths"};
  const auto at = std::find(keys.begin(), keys.end(), "it_sd_s");
  ASSERT_NE(at, keys.end());
  EXPECT_EQ(std::vector<std::string>(at, at + order.size()), order);
  EXPECT_DOUBLE_EQ(j["minute_volume_l_min"].get<double>(), 10);
  EXPECT_EQ(j["rr_source"], "breaths");
  EXPECT_DOUBLE_EQ(j["quality"].get<double>(), 0.93);
  EXPECT_DOUBLE_EQ(j["breaths"][0]["te_s"].get<double>(), 2.1);
  EXPECT_TRUE(j["cameras_used"].empty());

  BreathSummary none;  // nothing measured: nulls, and no rate source
  const auto n = nlohmann::json::parse(report_json(c, none));
  for (const char* k : {"te_s", "te_sd_s", "ie_ratio", "minute_volume_l_min", "rr_source"})
    EXPECT_TRUE(n[k].is_null()) << k;
  EXPECT_DOUBLE_EQ(n["quality"].get<double>(), 0);
}

TEST(VolumePlot, MarksEveryBreathAndEscapesTheTitle) {
  std::vector<VolumeSample> c;
  for (int i = 0; i < 210; ++i) c.push_back({i / 30.0, 1000 + 250 * std::sin(i / 30.0 * 2.1)});
  const std::string svg = volume_plot_svg(c, two_breaths(), "exp01 <a & b>");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  size_t circles = 0;
  for (size_t p = svg.find("<circle"); p != std::string::npos; p = svg.find("<circle", p + 1))
    ++circles;
  EXPECT_EQ(circles, 4u);  // a trough and a peak a breath
  EXPECT_NE(svg.find("exp01 &lt;a &amp; b&gt;"), std::string::npos);
  EXPECT_NE(svg.find("RR 20.0"), std::string::npos);
  BreathSummary none;
  EXPECT_NE(volume_plot_svg(c, none, "x").find("RR n/a"), std::string::npos);
}

}  // namespace
}  // namespace breathcam
