// breathcam analyse: a volume-time curve on its own (spec §6), from breathcam
// or any other instrument, → the breath analysis, report.json and the plot.
#include <cstdio>
#include <filesystem>
#include <system_error>
#include <utility>

#include "app/breath_summary.h"
#include "app/clinical_exports.h"
#include "app/commands.h"
#include "app/pipeline.h"
#include "breath/breath_analysis.h"
#include "io/error.h"
#include "io/volume_csv.h"
#include "report/report_json.h"
#include "report/volume_plot.h"

namespace fs = std::filesystem;

namespace breathcam::app {

namespace {

struct AnalyseArgs {
  std::string curve, out;
  bool invert = false;
  BreathFitOptions fit;
  ExportFlags exports;
};

void run(const AnalyseArgs& a) {
  check_export_flags(a.exports);
  std::vector<VolumeSample> curve = read_volume_curve(a.curve);
  if (a.invert)
    for (auto& s : curve) s.volume_ml = -s.volume_ml;
  BreathOptions options;
  options.fit = a.fit;
  const BreathSummary breaths = analyse_breaths(curve, options);
  const double duration_s = curve.back().t_s - curve.front().t_s;
  std::printf("%s: %zu samples over %.1f s (%.1f Hz)%s\n", a.curve.c_str(), curve.size(),
              duration_s, rate_hz(curve), a.invert ? ", sign inverted" : "");
  print_breath_summary(breaths);
  ReportContext rc;
  rc.session = a.curve;
  rc.method = "curve";  // spec §6; no cameras
  rc.duration_s = duration_s;
  rc.volume_rate_hz = rate_hz(curve);
  rc.flows = tidal_flow_parameters(curve, breaths.breaths);
  print_tidal_flow_summary(rc.flows);
  // Regional curves the file brings (breathcam's own, or a belt pair's
  // thorax and abdomen): the breaths' regional figures too.
  std::vector<std::string> notes;
  RegionalCurves regional = read_regional_curves(a.curve, notes);
  for (const std::string& n : notes) std::printf("note: %s\n", n.c_str());
  if (a.invert)
    for (std::vector<double>* v :
         {&regional.thorax_ml, &regional.abdomen_ml, &regional.left_ml, &regional.right_ml})
      for (double& x : *v) x = -x;
  if (!regional.thorax_ml.empty()) {  // thorax and abdomen come together
    ReportContext::Regions g;
    g.analysis = analyse_regions(curve, regional, breaths);
    print_regional_summary(g.analysis);
    rc.regions = g;
  }
  write_exports(a.exports, rc, curve, breaths, regional);
  if (a.out.empty()) return;
  const fs::path out(a.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) fail(a.out, "cannot create the output folder: " + ec.message());
  write_report_json((out / "report.json").string(), rc, breaths);
  // The plot shows the curve as analysed (inverted with --invert), breaths marked on it.
  PlotRegions plot_regions;
  if (rc.regions) plot_regions = {&regional, &rc.regions->analysis};
  write_volume_plot_svg((out / "volume.svg").string(), curve, breaths,
                        fs::path(a.curve).filename().string() + " — curve", plot_regions);
  std::printf("wrote %s: report.json, volume.svg\n", a.out.c_str());
}

}  // namespace

void add_analyse_command(CLI::App& app) {
  auto args = std::make_shared<AnalyseArgs>();
  CLI::App* cmd = app.add_subcommand(
      "analyse", "Analyse the breaths of a volume-time curve (volume.csv) from any instrument");
  cmd->add_option("curve", args->curve,
                  "CSV whose header names t_s (seconds, increasing) and volume_ml; other columns "
                  "are ignored")
      ->required();
  cmd->add_option("-o,--out", args->out,
                  "Output folder (report.json, volume.svg); without it, only print");
  cmd->add_flag("--invert", args->invert,
                "Flip the curve's sign before analysis, for curves that fall on inspiration: "
                "e.g. the distance from a camera in front of the patient to the chest");
  add_breath_fit_flags(cmd, args->fit, "auto");
  add_export_flags(cmd, args->exports);
  cmd->footer(
      "A curve from a belt, a spirometer or another camera is analysed once written as t_s,"
      "volume_ml; only its shape matters, so a unit other than mL just changes the volumes' "
      "unit.");
  cmd->callback([args] { run(*args); });
}

}  // namespace breathcam::app
