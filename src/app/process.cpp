// breathcam process: a session's depth frames → torso volume-time curve,
// breath analysis, report.json and a plot.
#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "app/pipeline.h"
#include "io/camera_file.h"
#include "io/error.h"
#include "io/session.h"

namespace fs = std::filesystem;

namespace breathcam::app {

namespace {

struct ProcessArgs {
  std::string session, rig, out;
  std::vector<double> roi;
  PipelineOptions pipeline;
};

void run(const ProcessArgs& a) {
  const Session session = open_session(a.session);
  const Rig rig = read_rig(a.rig);
  std::optional<Roi> roi;
  std::string roi_from;
  if (!a.roi.empty()) {
    roi = parse_roi_flag(a.roi);
    roi_from = "--roi";
  } else if (session.roi) {
    roi = *session.roi;
    roi_from = "session.json";
  }
  for (const auto& [name, cam] : rig.cameras) {
    bool in_session = false;
    for (const auto& c : session.cameras) in_session = in_session || c.name == name;
    if (!in_session)
      std::fprintf(stderr, "process: warning: rig camera %s is not in the session; ignored\n",
                   name.c_str());
  }
  PipelineResult r =
      run_pipeline(session_depth_frames(session), rig, roi, a.pipeline, a.session, a.out);
  if (!roi_from.empty()) r.roi_from = roi_from;
  std::printf("roi (%s): %s  (x %.3f…%.3f, y %.3f…%.3f, z %.3f…%.3f m)\n", r.roi_from.c_str(),
              roi_flag(r.roi).c_str(), r.roi.min.x(), r.roi.max.x(), r.roi.min.y(), r.roi.max.y(),
              r.roi.min.z(), r.roi.max.z());
  write_pipeline_outputs(a.out, a.session, a.pipeline, r);
  print_pipeline_summary(a.pipeline, r);
  std::printf("wrote %s: volume.csv, report.json, volume.svg, roi.json (reuse with --roi %s)\n",
              a.out.c_str(), roi_flag(r.roi).c_str());
}

}  // namespace

void add_process_command(CLI::App& app) {
  auto args = std::make_shared<ProcessArgs>();
  CLI::App* cmd = app.add_subcommand(
      "process", "Turn a session's depth frames into the torso volume-time curve");
  cmd->add_option("session", args->session, "Session directory")->required();
  cmd->add_option("--rig", args->rig, "Rig file from `breathcam calibrate`")->required();
  cmd->add_option("-o,--out", args->out,
                  "Output folder (volume.csv, report.json, volume.svg, roi.json)")
      ->required();
  cmd->add_option("--roi", args->roi,
                  "Region of interest, world metres: xmin,ymin,zmin,xmax,ymax,zmax")
      ->delimiter(',');
  add_pipeline_flags(cmd, args->pipeline);
  cmd->callback([args] { run(*args); });
}

}  // namespace breathcam::app
