#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "report/monitor_event_json.h"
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

// The live monitor's lines: a breath with regional figures carries them,
// its window's figures their shares, angle and label; without, they are null.
TEST(MonitorEventJson, RegionalFiguresWhenThereAreRegions) {
  MonitorEvent e;
  e.kind = MonitorEvent::Kind::Breath;
  e.breath.vt_ml = 30;
  RegionalBreath r;
  r.thorax_ml = -12, r.abdomen_ml = 42, r.left_ml = 14, r.right_ml = 16;
  r.taa_deg = 176.5;
  r.relation = PhaseRelation::Paradoxical;
  e.regional = r;
  e.figures.thorax_share_pct = -40;
  e.figures.taa_deg = 175;
  e.figures.phase_relation = PhaseRelation::Paradoxical;
  const nlohmann::ordered_json j = monitor_event_json(e);
  const auto& g = j.at("breath").at("regions");
  EXPECT_EQ(g.at("thorax_ml"), -12);
  EXPECT_EQ(g.at("right_ml"), 16);
  EXPECT_EQ(g.at("taa_deg"), 176.5);
  EXPECT_EQ(g.at("phase_relation"), "paradoxical");
  EXPECT_EQ(j.at("figures").at("thorax_share_pct"), -40);
  EXPECT_EQ(j.at("figures").at("phase_relation"), "paradoxical");
  EXPECT_TRUE(j.at("figures").at("left_share_pct").is_null());
  e.regional.reset();
  e.figures = {};
  const nlohmann::ordered_json k = monitor_event_json(e);
  EXPECT_FALSE(k.at("breath").contains("regions"));
  EXPECT_TRUE(k.at("figures").at("taa_deg").is_null());
  EXPECT_TRUE(k.at("figures").at("phase_relation").is_null());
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

// Breaths of raised cosines, V = Vt_k/2·(1 − cos(2π(t − kT)/T)) on [kT, (k+1)T]
// at 30 fps: the flow is analytic, π·Vt_k/T·sin(…), its peak π·Vt_k/T both
// ways, at a quarter and three quarters of the breath. Breath k is marked by
// hand: trough kT, peak kT + T/2, Vt its own. Curve from −T (a breath of the
// first Vt before the first marked one) to 6T, so no marked breath sits at an
// end.
constexpr double kPeriod = 4.0;
const std::vector<double> kVts = {400, 700, 450, 500, 600};  // median 500: breath 3

std::vector<VolumeSample> cosine_breaths() {
  std::vector<VolumeSample> c;
  for (int i = -30 * 4; i <= 30 * 24; ++i) {
    const double t = i / 30.0;
    const int k = std::clamp(static_cast<int>(std::floor(t / kPeriod)), 0, 4);
    const double vt = t < 0 || t >= 5 * kPeriod ? kVts[t < 0 ? 0 : 4] : kVts[k];
    c.push_back({t, 1000 + vt / 2 * (1 - std::cos(2 * M_PI * t / kPeriod))});
  }
  return c;
}

BreathSummary cosine_summary() {
  BreathSummary b;
  for (size_t k = 0; k < kVts.size(); ++k) {
    const double t = k * kPeriod;
    b.breaths.push_back({t, t + kPeriod / 2, t + kPeriod, kVts[k], kVts[k], kVts[k], kPeriod / 2,
                         kPeriod / 2, std::nullopt});
  }
  b.rr_bpm = 60 / kPeriod;
  b.vt_ml = 530;
  return b;
}

size_t count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

// The points="x,y x,y …" of the first polyline of `cls` in the SVG.
std::vector<std::pair<double, double>> polyline_points(const std::string& svg,
                                                       const std::string& cls) {
  const size_t at = svg.find("class=\"" + cls + "\"");
  if (at == std::string::npos) return {};
  const size_t p = svg.find("points=\"", at) + 8, e = svg.find('"', p);
  std::istringstream in(svg.substr(p, e - p));
  std::vector<std::pair<double, double>> out;
  double x, y;
  char comma;
  while (in >> x >> comma >> y) out.emplace_back(x, y);
  return out;
}

// Smoothing keeps 97.9 % of a sine's peak flow (tidal_flow.h), and the loop's
// volume is that flow integrated: both within 3 % of the analytic figures.
TEST(FlowVolumeLoops, MatchAnalyticVtAndPeakFlow) {
  const auto c = cosine_breaths();
  const BreathSummary b = cosine_summary();
  const FlowVolumeLoops f = flow_volume_loops(c, b.breaths);
  EXPECT_TRUE(f.note.empty()) << f.note;
  ASSERT_EQ(f.loops.size(), kVts.size());
  ASSERT_TRUE(f.typical.has_value());
  EXPECT_EQ(*f.typical, 3u);  // Vt 500, the median
  for (size_t k = 0; k < kVts.size(); ++k) {
    const auto& l = f.loops[k];
    ASSERT_GE(l.size(), 100u) << k;  // 4 s at 30 fps
    double v_max = -1e9, q_min = 1e9, q_max = -1e9;
    size_t at_v_max = 0;
    for (size_t i = 0; i < l.size(); ++i) {
      if (l[i].first > v_max) v_max = l[i].first, at_v_max = i;
      q_min = std::min(q_min, l[i].second), q_max = std::max(q_max, l[i].second);
    }
    const double peak = M_PI * kVts[k] / kPeriod;  // 314…550 mL/s
    EXPECT_NEAR(v_max, kVts[k], 0.03 * kVts[k]) << k;
    EXPECT_NEAR(l.back().first, 0, 0.01 * kVts[k]) << k;  // back to the start
    EXPECT_NEAR(q_max, peak, 0.03 * peak) << k;           // inspiration: positive here
    EXPECT_NEAR(q_min, -peak, 0.03 * peak) << k;
    // Volume is largest at end-inspiration, half way through the breath.
    EXPECT_NEAR(static_cast<double>(at_v_max) / l.size(), 0.5, 0.02) << k;
  }
  EXPECT_NEAR(f.volume_max_ml, 700, 21);
  EXPECT_NEAR(f.volume_min_ml, 0, 3);
  EXPECT_NEAR(f.flow_max_ml_s, M_PI * 700 / kPeriod, 0.03 * M_PI * 700 / kPeriod);
  EXPECT_NEAR(f.flow_min_ml_s, -M_PI * 700 / kPeriod, 0.03 * M_PI * 700 / kPeriod);
  // A symmetric breath: the peak expiratory flow half way through expiration.
  ASSERT_TRUE(f.indices.tptef_te && f.indices.vptef_ve);
  EXPECT_NEAR(*f.indices.tptef_te, 0.5, 0.02);
  EXPECT_NEAR(*f.indices.vptef_ve, 0.5, 0.02);
  EXPECT_EQ(f.indices.breaths, 5);
}

TEST(VolumePlot, DrawsTheLoopsExpirationUp) {
  const auto c = cosine_breaths();
  const std::string svg = volume_plot_svg(c, cosine_summary(), "cosines");
  EXPECT_NE(svg.find("width=\"1440\" height=\"420\""), std::string::npos);
  EXPECT_EQ(count(svg, "class=\"fv-panel\""), 1u);
  EXPECT_EQ(count(svg, "class=\"fv-loop\""), 4u);  // the faint ones
  EXPECT_EQ(count(svg, "class=\"fv-loop fv-typical\""), 1u);
  EXPECT_EQ(count(svg, "class=\"fv-ptef\""), 1u);
  EXPECT_EQ(count(svg, "<circle"), 10u);  // the time plot's marks: a trough and a peak a breath
  EXPECT_NE(svg.find("expiration up (+)"), std::string::npos);
  EXPECT_NE(svg.find("tPTEF/tE 0.50 ± 0.00"), std::string::npos);
  EXPECT_NE(svg.find("breath 4, Vt 500 mL"), std::string::npos);
  // Drawn as the convention says: the zero-flow line's y, then the typical
  // loop's inspiration (first half) below it on the page and its expiration
  // above, to the right of the panel's left edge (the time plot's 1000 px).
  const size_t z = svg.find("class=\"fv-zero\"");
  ASSERT_NE(z, std::string::npos);
  double y0 = 0;
  ASSERT_EQ(std::sscanf(svg.c_str() + svg.find("y1=\"", z), "y1=\"%lf", &y0), 1);
  const auto p = polyline_points(svg, "fv-loop fv-typical");
  ASSERT_GE(p.size(), 100u);
  const auto& insp = p[p.size() / 4];
  const auto& exp = p[3 * p.size() / 4];
  EXPECT_GT(insp.second, y0 + 50);  // SVG y grows downward
  EXPECT_LT(exp.second, y0 - 50);
  for (const auto& [x, y] : p) EXPECT_GT(x, 1000);
  // The end-inspiratory point is right of the start, by Vt on the volume axis.
  EXPECT_GT(p[p.size() / 2].first, p.front().first + 100);
}

TEST(VolumePlot, NoBreathsNoLoop) {
  const auto c = cosine_breaths();
  BreathSummary none;
  const FlowVolumeLoops f = flow_volume_loops(c, none.breaths);
  EXPECT_TRUE(f.loops.empty());
  EXPECT_FALSE(f.typical.has_value());
  EXPECT_EQ(f.note, "no breaths");
  const std::string svg = volume_plot_svg(c, none, "flat");
  EXPECT_EQ(count(svg, "fv-loop"), 0u);
  EXPECT_NE(svg.find("no flow–volume loop: no breaths"), std::string::npos);
  EXPECT_NE(svg.find("tPTEF/tE n/a"), std::string::npos);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  // No samples, or one: no crash, no loop.
  for (const auto& tiny : {std::vector<VolumeSample>{}, std::vector<VolumeSample>{{0, 1}}})
    EXPECT_EQ(count(volume_plot_svg(tiny, cosine_summary(), "tiny"), "fv-loop"), 0u);
  // A curve the flow refuses (time going back): the plot says why, no throw.
  auto bad = c;
  bad[200].t_s = bad[199].t_s;
  const FlowVolumeLoops g = flow_volume_loops(bad, cosine_summary().breaths);
  EXPECT_FALSE(g.typical.has_value());
  EXPECT_EQ(g.note.rfind("no flow: ", 0), 0u) << g.note;
  EXPECT_EQ(count(volume_plot_svg(bad, cosine_summary(), "bad"), "fv-loop"), 0u);
}

}  // namespace
}  // namespace breathcam
