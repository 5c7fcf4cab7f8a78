// breathcam calibrate: each camera's pose in the board's world frame, as a rig file.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "app/frame_input.h"
#include "app/network_flags.h"
#include "app/stop_signal.h"
#include "calib/calibrate.h"
#include "io/board_file.h"
#include "io/camera_file.h"
#include "io/error.h"
#include "io/frame_source.h"
#include "io/session.h"
#include "net/network_source.h"

namespace fs = std::filesystem;

namespace breathcam::app {

namespace {

struct CalibrateArgs {
  std::vector<std::string> inputs;
  RecordingFlags recording;
  std::vector<std::string> subscribe;  // capture agents instead of inputs
  std::string curve_keys;              // --subscribe: "" (loopback only) or the keys' folder
  double duration_s = 10;              // …and how long to take frames from them
  std::string board;
  std::string out;
  std::string method = "pattern";
  int min_corners = 8;
  int max_frames = 0;
  double depth_offset_sigma_mm = 2.0;
};

void run(const CalibrateArgs& a) {
  const Board board = read_board(a.board);
  std::unique_ptr<FrameSource> source;
  std::string label;
  if (!a.subscribe.empty()) {
    if (!a.inputs.empty()) throw Error("calibrate: give a session or --subscribe, not both");
    // The board from the agents' IR: frames for --duration seconds (or until they stop).
    catch_stop_signals();
    net::NetworkSourceOptions no;
    no.duration_s = a.duration_s;
    no.idle_end_s = 2;
    no.stop = stop_requested;
    no.curve = net::subscriber_keys(a.curve_keys, a.subscribe);
    source = net::open_network_source(a.subscribe, no);
    for (const std::string& e : a.subscribe) label += (label.empty() ? "" : " ") + e;
  } else {
    if (a.inputs.empty()) throw Error("calibrate: give a calibration session or --subscribe");
    const FrameInput input = open_frame_input(a.inputs, a.recording, "calibrate", {true, true});
    source = open_frames(input);
    label = input.label;
  }
  CalibrationOptions o;
  o.method = parse_calibration_method(a.method);
  o.min_corners = a.min_corners;
  o.max_frames = a.max_frames;
  o.depth_offset_sigma_mm = a.depth_offset_sigma_mm;
  std::fprintf(stderr, "calibrate: %s, %zu cameras, board %d×%d × %.0f mm %s, method %s\n",
               label.c_str(), source->cameras().size(), board.squares_x, board.squares_y,
               board.square_length_m * 1000, board.dictionary.c_str(), a.method.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  const CalibrationResult r = calibrate(*source, board, o, [&](int64_t done, int64_t total) {
    if (total < 0)  // a live stream
      std::fprintf(stderr, "\rcalibrate: %lld frames", static_cast<long long>(done));
    else
      std::fprintf(stderr, "\rcalibrate: %lld/%lld frames", static_cast<long long>(done),
                   static_cast<long long>(total));
    if (done == total) std::fprintf(stderr, "\n");
  });
  if (source->size_hint() < 0) std::fprintf(stderr, "\n");
  write_rig(a.out, r.rig);
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::printf("%-6s %11s %8s %12s %9s %10s %10s %11s %10s\n", "camera", "frames", "corners",
              "residual_mm", "plane_mm", "offset_mm", "height_m", "distance_m", "angle_deg");
  for (const CameraCalibration& c : r.cameras) {
    char frames[32];
    std::snprintf(frames, sizeof frames, "%d/%d", c.frames_used, c.frames_total);
    std::printf("%-6s %11s %8d %12.2f %9.2f %10.2f %10.3f %11.3f %10.1f\n", c.name.c_str(), frames,
                c.corners, c.residual_mm, c.plane_rms_mm, c.depth_offset_mm, c.height_m,
                c.distance_m, c.view_angle_deg);
  }
  if (o.method == CalibrationMethod::Pattern) {
    // The pattern fit, and how far each pose can be trusted.
    // The bounds hold at 95 % confidence (a jackknife over the board's quarters).
    std::printf("%-6s %15s %13s %10s %12s %10s %9s\n", "camera", "rotation_±deg", "centre_±mm",
                "pixels", "residual_gl", "contrast", "blur_px");
    for (const CameraCalibration& c : r.cameras)
      std::printf("%-6s %15.3f %13.2f %10d %12.2f %10.1f %9.2f\n", c.name.c_str(),
                  c.rotation_bound_deg, c.centre_bound_mm, c.pattern_pixels, c.pattern_rms,
                  c.pattern_contrast, c.blur_px);
  }
  // How well the calibrated cameras agree on the mattress and board.
  for (size_t i = 0; i < r.cameras.size(); ++i)
    for (size_t j = i + 1; j < r.cameras.size(); ++j) {
      const OverlapStats ov = camera_overlap(r.mean_depth[i], r.cameras[i].parameters,
                                             r.mean_depth[j], r.cameras[j].parameters);
      if (ov.pixels == 0)
        std::printf("%s ↔ %s: no surface seen by both\n", r.cameras[i].name.c_str(),
                    r.cameras[j].name.c_str());
      else
        std::printf("%s ↔ %s: agree to %.2f mm RMS (mean %+.2f mm) over %lld pixels of the bed\n",
                    r.cameras[i].name.c_str(), r.cameras[j].name.c_str(), ov.rms_mm, ov.mean_mm,
                    static_cast<long long>(ov.pixels));
    }
  std::printf("wrote %s (%.1f s)\n", a.out.c_str(), el);
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Find every camera's pose from a session of the ChArUco board on the bed; write a rig file");
  cmd->add_option("session", args->inputs,
                  "Calibration session, or recordings (.mkv, .bag; one per camera) or a folder "
                  "of them: the board on the mattress, IR (or colour) and depth");
  cmd->add_option("--subscribe", args->subscribe,
                  "Capture agents' endpoints instead (breathcam capture --publish; repeatable)");
  add_curve_keys_flag(cmd, args->curve_keys, false);
  cmd->add_option("--duration", args->duration_s,
                  "--subscribe: seconds of frames to take from the agents")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--board", args->board, "Board file (board.json)")->required();
  cmd->add_option("-o,--out", args->out,
                  "Rig file to write (rig.json); written only if every camera calibrates")
      ->required();
  cmd->add_option(
         "--method", args->method,
         "pattern: the printed board fitted to the IR image over all its pixels (default); "
         "combined: image corners on the depth-fitted board plane; depth: the paper's "
         "depth-lifted corners; pnp: image corners only")
      ->capture_default_str()
      ->check(CLI::IsMember({"pattern", "combined", "depth", "pnp"}));
  cmd->add_option("--min-corners", args->min_corners, "Board corners a camera must see")
      ->capture_default_str()
      ->check(CLI::Range(4, 1000));
  cmd->add_option("--max-frames", args->max_frames,
                  "Use at most this many frames per camera (0: all)")
      ->capture_default_str();
  cmd->add_option("--depth-offset-sigma", args->depth_offset_sigma_mm,
                  "Expected depth offset of the sensor, mm (weighs depth against the board's size)")
      ->capture_default_str();
  add_recording_flags(cmd, args->recording);
  cmd->callback([args] { run(*args); });
}

}  // namespace breathcam::app
