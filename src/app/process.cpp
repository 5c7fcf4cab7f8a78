// breathcam process: a session's depth frames → torso volume-time curve,
// breath analysis, report.json and a plot.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "app/clinical_exports.h"
#include "app/commands.h"
#include "app/frame_input.h"
#include "app/pipeline.h"
#include "io/camera_file.h"
#include "io/error.h"
#include "io/session.h"

namespace fs = std::filesystem;

namespace breathcam::app {

namespace {

struct ProcessArgs {
  std::vector<std::string> inputs;  // a session folder, or recordings (one per camera)
  RecordingFlags recording;
  std::string session, rig, out;
  std::vector<double> roi;
  PipelineOptions pipeline;
  ExportFlags exports;
};

void run(ProcessArgs a) {
  check_export_flags(a.exports);
  const FrameInput input = open_frame_input(a.inputs, a.recording, "process");
  a.session = input.label;
  const Rig rig = read_rig(a.rig);
  // Depth only: the pipeline reads no IR.
  const SourceFactory frames = [&input] { return open_frames(input); };
  std::vector<std::string> names;
  for (const CameraInfo& c : input.cameras) names.push_back(c.name);
  const std::optional<Session>& session = input.session;
  const bool recordings = !session;
  std::optional<Roi> roi;
  std::string roi_from;
  if (!a.roi.empty()) {
    roi = parse_roi_flag(a.roi);
    roi_from = "--roi";
  } else if (session && session->roi) {
    roi = *session->roi;
    roi_from = "session.json";
  }
  for (const auto& [name, cam] : rig.cameras)
    if (std::find(names.begin(), names.end(), name) == names.end())
      std::fprintf(stderr, "process: warning: rig camera %s is not in the %s; ignored\n",
                   name.c_str(), recordings ? "recordings" : "session");
  PipelineResult r = run_pipeline(frames, rig, roi, a.pipeline, a.session, a.out);
  if (!roi_from.empty()) r.roi_from = roi_from;
  std::printf("roi (%s): %s  (x %.3f…%.3f, y %.3f…%.3f, z %.3f…%.3f m)\n", r.roi_from.c_str(),
              roi_flag(r.roi).c_str(), r.roi.min.x(), r.roi.max.x(), r.roi.min.y(), r.roi.max.y(),
              r.roi.min.z(), r.roi.max.z());
  const ReportContext rc = write_pipeline_outputs(a.out, a.session, a.pipeline, r);
  print_pipeline_summary(a.pipeline, r);
  std::printf("wrote %s: volume.csv, report.json, volume.svg, roi.json (reuse with --roi %s)\n",
              a.out.c_str(), roi_flag(r.roi).c_str());
  write_exports(a.exports, rc, r.curve, r.breaths,
                rc.regions ? regional_curves(r.regions) : RegionalCurves{});
}

}  // namespace

void add_process_command(CLI::App& app) {
  auto args = std::make_shared<ProcessArgs>();
  CLI::App* cmd = app.add_subcommand(
      "process", "Turn a session's depth frames into the torso volume-time curve");
  cmd->add_option(
         "session", args->inputs,
         "Session folder, recordings (.mkv, .bag; one per camera), or a folder of recordings")
      ->required();
  cmd->add_option("--rig", args->rig, "Rig file from `breathcam calibrate`")->required();
  cmd->add_option("-o,--out", args->out,
                  "Output folder (volume.csv, report.json, volume.svg, roi.json)")
      ->required();
  cmd->add_option("--roi", args->roi,
                  "Region of interest, world metres: xmin,ymin,zmin,xmax,ymax,zmax")
      ->delimiter(',');
  add_pipeline_flags(cmd, args->pipeline);
  add_export_flags(cmd, args->exports);
  add_recording_flags(cmd, args->recording);
  cmd->callback([args] { run(*args); });
}

}  // namespace breathcam::app
