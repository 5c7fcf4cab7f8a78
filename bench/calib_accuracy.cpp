// Calibration accuracy on simulated rigs: rotation and camera-centre error
// against the true rig, and how well two calibrated cameras agree on a static
// torso. Prints a Markdown table (docs/calibration.md quotes it).
//
//   ./build/bench/calib_accuracy [--seeds N] [--frames N]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "calib/calibrate.h"
#include "io/error.h"
#include "io/frame_source.h"
#include "sim/presets.h"
#include "sim/simulation.h"

using namespace breathcam;

namespace {

struct RigCase {
  const char* name;
  sim::RigSpec spec;
  Board board = sim::default_board();
};

double rotation_error_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::AngleAxisd d(a.linear() * b.linear().transpose());
  return std::abs(d.angle()) * 180 / 3.14159265358979323846;
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 3;
  double calib_s = 0.5;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--seeds")) seeds = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--calib-seconds")) calib_s = std::atof(argv[i + 1]);
  }
  std::vector<RigCase> cases;
  {
    sim::RigSpec r;  // the paper's: 2 × Kinect v2, 45°, 1 m
    cases.push_back({"paper: Kinect v2, 45°, 1.0 m", r});
    // Far and oblique: a Kinect v2 cannot read the A3 board there; an A1 print (100 mm squares) it
    // can.
    r.elevation_deg = 30;
    r.distance_m = 1.5;
    Board a1 = sim::default_board();
    a1.square_length_m = 0.10;
    a1.marker_length_m = 0.075;
    cases.push_back({"Kinect v2, 30°, 1.5 m, 100 mm squares", r, a1});
    r.elevation_deg = 60;
    r.distance_m = 0.8;
    cases.push_back({"Kinect v2, 60°, 0.8 m", r});
    sim::RigSpec az;
    az.sensor = sim::SensorKind::AzureKinectNfov;
    az.distance_m = 1.2;
    az.fps = {30, 15};
    cases.push_back({"Azure NFOV 640×576, 45°, 1.2 m, 30/15 fps", az});
    // A camera low at the side (a rail or monitor arm) and one steeper, with a small 5 × 4 board.
    sim::RigSpec low = az;
    low.elevations_deg = {35, 60};
    low.distances_m = {1.2, 1.0};
    Board small = sim::default_board();
    small.squares_x = 5;
    small.squares_y = 4;
    cases.push_back({"Azure NFOV 640×576, 35° at 1.2 m and 60° at 1.0 m, 5×4 board", low, small});
  }
  const CalibrationMethod methods[] = {CalibrationMethod::Pattern, CalibrationMethod::Combined,
                                       CalibrationMethod::Depth, CalibrationMethod::Pnp};
  constexpr int kMethods = 4;
  std::printf(
      "| rig | method | rotation error, worst (°) | centre error, worst (mm) | residual_mm, mean | "
      "overlap RMS, drift off, worst (mm) | same through the true rig (mm) | overlap RMS, drift "
      "on, worst (mm) | 95 %% bounds hold (rotation, centre) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  struct Stats {
    double rot = 0, centre = 0, residual = 0, overlap = 0, overlap_still = 0, floor = 0;
    int n = 0;
    int rot_bracketed = 0, centre_bracketed = 0;  // pattern: the printed 95 % bounds hold
    std::string failure;
  };
  for (const RigCase& rc : cases) {
    Stats stats[kMethods];
    for (int seed = 1; seed <= seeds; ++seed) {
      sim::PresetOptions o;
      o.seed = static_cast<uint64_t>(seed);
      o.rig = rc.spec;
      o.calib_duration_s = calib_s;
      o.duration_s = 0.5;
      o.experiments = {1};
      o.board = rc.board;
      const sim::Preset p = sim::make_preset("paper-table1", o);
      const sim::SimulatedSession calib(p.sessions[0].spec);
      std::vector<Frame> frames;
      for (auto src = calib.frame_source(); auto f = src->next();) frames.push_back(std::move(*f));
      // A static torso seen by the same rig: the overlap check.
      sim::SessionSpec still = p.sessions[1].spec;
      still.ventilator.reset();
      const sim::SimulatedSession scene(still);
      std::vector<DepthAverager> avg(scene.cameras().size());
      for (auto src = scene.frame_source(); auto f = src->next();) avg[f->camera].add(f->depth);
      // The same with the sensors' common-mode depth shifts off: what is left is calibration.
      sim::SessionSpec steady = still;
      for (auto& cam : steady.cameras) {
        cam.sensor.frame_offset_sigma_mm = cam.sensor.drift_sigma_mm = 0;
        cam.sensor.drift_rate_mm_per_min = cam.sensor.radial_drift_sigma_mm = 0;
      }
      const sim::SimulatedSession steady_scene(steady);
      std::vector<DepthAverager> avg_steady(scene.cameras().size());
      for (auto src = steady_scene.frame_source(); auto f = src->next();)
        avg_steady[f->camera].add(f->depth);
      for (int k = 0; k < kMethods; ++k) {
        Stats& st = stats[k];
        if (!st.failure.empty()) continue;
        CalibrationOptions co;
        co.method = methods[k];
        CalibrationResult res;
        try {
          auto src = make_memory_source(calib.cameras(), frames);
          res = calibrate(*src, p.board, co);
        } catch (const Error& e) {
          st.failure = "failed (seed " + std::to_string(seed) + "): " + e.what();
          continue;
        }
        const auto& names = calib.cameras();
        for (size_t c = 0; c < names.size(); ++c) {
          const auto& truth = calib.spec().cameras[c].world_to_camera;
          const auto& est = res.rig.cameras.at(names[c].name).world_to_camera;
          const double rot = rotation_error_deg(est, truth);
          const double centre =
              (truth.inverse().translation() - est.inverse().translation()).norm() * 1000;
          st.rot = std::max(st.rot, rot);
          st.centre = std::max(st.centre, centre);
          st.rot_bracketed += rot <= res.cameras[c].rotation_bound_deg;
          st.centre_bracketed += centre <= res.cameras[c].centre_bound_mm;
          st.residual += res.cameras[c].residual_mm;
          ++st.n;
        }
        const OverlapStats ov = camera_overlap(avg[0].mean(), res.rig.cameras.at(names[0].name),
                                               avg[1].mean(), res.rig.cameras.at(names[1].name));
        st.overlap = std::max(st.overlap, ov.rms_mm);
        const OverlapStats ovs =
            camera_overlap(avg_steady[0].mean(), res.rig.cameras.at(names[0].name),
                           avg_steady[1].mean(), res.rig.cameras.at(names[1].name));
        st.overlap_still = std::max(st.overlap_still, ovs.rms_mm);
        // The floor: the same comparison through the true rig (noise, edges, sampling).
        const OverlapStats ovt = camera_overlap(
            avg_steady[0].mean(), {names[0].intrinsics, calib.spec().cameras[0].world_to_camera},
            avg_steady[1].mean(), {names[1].intrinsics, calib.spec().cameras[1].world_to_camera});
        st.floor = std::max(st.floor, ovt.rms_mm);
      }
    }
    for (int k = 0; k < kMethods; ++k) {
      const Stats& st = stats[k];
      if (!st.failure.empty())
        std::printf("| %s | %s | %s | | | | | | |\n", rc.name, to_string(methods[k]),
                    st.failure.c_str());
      else if (methods[k] == CalibrationMethod::Pattern)
        std::printf("| %s | %s | %.3f | %.2f | %.2f | %.2f | %.2f | %.2f | %d/%d, %d/%d |\n",
                    rc.name, to_string(methods[k]), st.rot, st.centre, st.residual / st.n,
                    st.overlap_still, st.floor, st.overlap, st.rot_bracketed, st.n,
                    st.centre_bracketed, st.n);
      else
        std::printf("| %s | %s | %.3f | %.2f | %.2f | %.2f | %.2f | %.2f | |\n", rc.name,
                    to_string(methods[k]), st.rot, st.centre, st.residual / st.n, st.overlap_still,
                    st.floor, st.overlap);
    }
    std::fflush(stdout);
  }
  return 0;
}
