// breathcam process: depth frames → torso volume-time curve (volume.csv).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "app/commands.h"
#include "io/camera_file.h"
#include "io/error.h"
#include "io/frame_source.h"
#include "io/session.h"
#include "io/volume_csv.h"
#include "volume/auto_roi.h"
#include "volume/heightfield_volume.h"

namespace fs = std::filesystem;

namespace breathcam::app {

namespace {

struct ProcessArgs {
  std::string session, rig, out;
  std::string method = "heightfield";
  std::vector<double> roi;
  double cell_mm = 3.0;
  bool no_mattress = false;
  double min_coverage = 0.5;
};

std::string roi_flag(const Roi& r) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.3f,%.3f,%.3f,%.3f,%.3f,%.3f", r.min.x(), r.min.y(), r.min.z(),
                r.max.x(), r.max.y(), r.max.z());
  return buf;
}

void run(const ProcessArgs& a) {
  const Session session = open_session(a.session);
  const Rig rig = read_rig(a.rig);
  Roi roi;
  std::string roi_from;
  if (!a.roi.empty()) {
    if (a.roi.size() != 6)
      throw Error("--roi: give six numbers xmin,ymin,zmin,xmax,ymax,zmax (metres, world frame)");
    roi.min = {a.roi[0], a.roi[1], a.roi[2]};
    roi.max = {a.roi[3], a.roi[4], a.roi[5]};
    if (!(roi.min.array() < roi.max.array()).all())
      throw Error("--roi: min must be below max on every axis");
    roi_from = "--roi";
  } else if (session.roi) {
    roi = *session.roi;
    roi_from = "session.json";
  } else {
    std::fprintf(stderr,
                 "process: no ROI given: looking for the breathing torso in the first %.0f s…\n",
                 AutoRoiOptions{}.seconds);
    SessionSourceOptions so;
    so.load_ir = false;
    auto src = open_session_source(session, so);
    const AutoRoi found = find_breathing_roi(*src, rig);
    roi = found.roi;
    roi_from = "automatic: " + std::to_string(found.moving_cells) +
               " cm² moving with the breathing in " +
               std::to_string(static_cast<int>(found.seconds_used)) + " s";
  }
  for (const auto& [name, cam] : rig.cameras) {
    bool in_session = false;
    for (const auto& c : session.cameras) in_session = in_session || c.name == name;
    if (!in_session)
      std::fprintf(stderr, "process: warning: rig camera %s is not in the session; ignored\n",
                   name.c_str());
  }
  std::printf("roi (%s): %s  (x %.3f…%.3f, y %.3f…%.3f, z %.3f…%.3f m)\n", roi_from.c_str(),
              roi_flag(roi).c_str(), roi.min.x(), roi.max.x(), roi.min.y(), roi.max.y(),
              roi.min.z(), roi.max.z());

  SessionSourceOptions so;
  so.load_ir = false;
  auto source = open_session_source(session, so);
  HeightfieldOptions ho;
  ho.cell_m = a.cell_mm / 1000;
  ho.mattress_reference = !a.no_mattress;
  HeightfieldVolume hv(source->cameras(), rig, roi, ho);

  std::vector<VolumeSample> curve;
  int64_t low_coverage = 0, frames = 0;
  double coverage_sum = 0;
  const int64_t total = source->size_hint();
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  hv.set_observer([&](const VolumeSample& s, const HeightGrid&, double coverage) {
    if (coverage < a.min_coverage) {
      ++low_coverage;
      return;
    }
    coverage_sum += coverage;
    curve.push_back(s);
  });

  while (auto f = source->next()) {
    hv.push(*f);  // samples arrive through the observer
    ++frames;
    const auto now = std::chrono::steady_clock::now();
    if (now - last > std::chrono::seconds(1) || frames == total) {
      last = now;
      std::fprintf(stderr, "\rprocess: %lld/%lld frames, %zu samples",
                   static_cast<long long>(frames), static_cast<long long>(total), curve.size());
    }
  }
  hv.finish();
  std::fprintf(stderr, "\n");
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (curve.empty())
    throw Error(
        a.session + ": no volume sample: the ROI " + roi_flag(roi) +
        " is empty, outside every camera's view, or the depth frames hold no measurements there");

  fs::create_directories(a.out);
  write_volume_csv((fs::path(a.out) / "volume.csv").string(), curve);
  write_roi((fs::path(a.out) / "roi.json").string(), roi);
  std::vector<std::string> warnings = hv.warnings();
  if (low_coverage > 0)
    warnings.push_back(std::to_string(low_coverage) + " samples dropped: cameras saw less than " +
                       std::to_string(static_cast<int>(a.min_coverage * 100)) + " % of the ROI");
  const double span = curve.back().t_s - curve.front().t_s;
  std::printf("%zu volume samples over %.1f s (%.1f Hz), cameras used: ", curve.size(), span,
              span > 0 ? (curve.size() - 1) / span : 0.0);
  for (const auto& c : hv.cameras_used()) std::printf("%s ", c.c_str());
  std::printf(
      "\nROI seen: %.0f %% of its cells on average; processed in %.1f s (%.2f ms a sample)\n",
      100 * coverage_sum / curve.size(), el, 1000 * el / curve.size());
  for (const auto& w : warnings) std::printf("warning: %s\n", w.c_str());
  std::printf("wrote %s and roi.json (reuse with --roi %s)\n",
              (fs::path(a.out) / "volume.csv").string().c_str(), roi_flag(roi).c_str());
}

}  // namespace

void add_process_command(CLI::App& app) {
  auto args = std::make_shared<ProcessArgs>();
  CLI::App* cmd = app.add_subcommand(
      "process", "Turn a session's depth frames into the torso volume-time curve");
  cmd->add_option("session", args->session, "Session directory")->required();
  cmd->add_option("--rig", args->rig, "Rig file from `breathcam calibrate`")->required();
  cmd->add_option("-o,--out", args->out, "Output folder (volume.csv)")->required();
  cmd->add_option("--method", args->method, "Volume method")
      ->capture_default_str()
      ->check(CLI::IsMember({"heightfield"}));
  cmd->add_option("--roi", args->roi,
                  "Region of interest, world metres: xmin,ymin,zmin,xmax,ymax,zmax")
      ->delimiter(',');
  cmd->add_option("--cell-mm", args->cell_mm, "heightfield: grid cell, mm")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 20.0));
  cmd->add_flag("--no-mattress-reference", args->no_mattress,
                "heightfield: do not cancel the cameras' common depth shifts with the mattress");
  cmd->add_option("--min-coverage", args->min_coverage,
                  "Drop samples where cameras saw less of the ROI than this")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->callback([args] { run(*args); });
}

}  // namespace breathcam::app
