#include "calib/calibrate.h"

#include <cmath>

#include "io/frame_source.h"
#include "io/pinhole.h"
#include "pose_error.h"
#include "sim/presets.h"
#include "sim/simulation.h"
#include "test_util.h"

namespace breathcam {
namespace {

// The default (paper) rig's calibration session and one breathing session,
// rendered once for all tests.
struct Fixture {
  sim::Preset preset;
  std::unique_ptr<sim::SimulatedSession> calib, experiment;
  std::vector<Frame> calib_frames;
  Fixture() {
    sim::PresetOptions o;
    o.experiments = {1};
    o.duration_s = 0.3;
    preset = sim::make_preset("paper-table1", o);
    calib = std::make_unique<sim::SimulatedSession>(preset.sessions[0].spec);
    sim::SessionSpec e = preset.sessions[1].spec;
    e.ir = true;
    experiment = std::make_unique<sim::SimulatedSession>(e);
    for (auto s = calib->frame_source(); auto f = s->next();) calib_frames.push_back(std::move(*f));
  }
  std::unique_ptr<FrameSource> source() const {
    return make_memory_source(calib->cameras(), calib_frames);
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

TEST(Calibrate, DefaultRigWithinGoals) {
  const Fixture& f = fixture();
  auto src = f.source();
  const CalibrationResult r = calibrate(*src, f.preset.board);
  ASSERT_EQ(r.cameras.size(), 2u);
  for (size_t c = 0; c < 2; ++c) {
    const auto& cam = r.cameras[c];
    const Eigen::Isometry3d& truth = f.calib->spec().cameras[c].world_to_camera;
    const Eigen::Isometry3d& est = cam.parameters.world_to_camera;
    const double rot_deg = test::rotation_error_deg(est, truth);
    const double centre_mm = test::centre_error_mm(est, truth);
    // Issue 13's goals: 0.1°, 1.5 mm; the pattern fit does far better.
    EXPECT_LT(rot_deg, 0.05) << cam.name;
    EXPECT_LT(centre_mm, 0.8) << cam.name;
    EXPECT_GT(cam.rotation_bound_deg, 0) << cam.name;
    EXPECT_GT(cam.centre_bound_mm, 0) << cam.name;
    EXPECT_GT(cam.pattern_pixels, 1000) << cam.name;
    EXPECT_EQ(cam.corners, 24) << cam.name;
    EXPECT_EQ(cam.frames_used, cam.frames_total) << cam.name;
    EXPECT_GT(cam.residual_mm, 0.0);
    EXPECT_LT(cam.residual_mm, 1.0);
    EXPECT_DOUBLE_EQ(r.rig.residual_mm.at(cam.name), cam.residual_mm);
    // The paper's placement: 45° above the bed, 1 m away.
    EXPECT_NEAR(cam.view_angle_deg, 45.0, 0.3);
    EXPECT_NEAR(cam.height_m, truth.inverse().translation().z(), 0.003);
  }
}

TEST(Calibrate, EveryMethodRecoversThePose) {
  const Fixture& f = fixture();
  for (CalibrationMethod m : {CalibrationMethod::Pattern, CalibrationMethod::Combined,
                              CalibrationMethod::Depth, CalibrationMethod::Pnp}) {
    auto src = f.source();
    CalibrationOptions o;
    o.method = m;
    const CalibrationResult r = calibrate(*src, f.preset.board, o);
    for (size_t c = 0; c < 2; ++c) {
      const Eigen::Isometry3d& truth = f.calib->spec().cameras[c].world_to_camera;
      const Eigen::Isometry3d& est = r.cameras[c].parameters.world_to_camera;
      EXPECT_LT((est.inverse().translation() - truth.inverse().translation()).norm(), 0.005)
          << to_string(m);
    }
  }
}

// A camera low at the side (35° above the bed at 1.2 m), one steeper, a
// small 5 × 4 board: the corners alone left the low one 1.9 mm off.
TEST(Calibrate, LowCameraAndSmallBoardWithinGoals) {
  sim::PresetOptions o;
  o.experiments = {1};
  o.duration_s = 0.2;
  o.calib_duration_s = 0.3;
  o.rig.sensor = sim::SensorKind::AzureKinectNfov;
  o.rig.elevations_deg = {35, 60};
  o.rig.distances_m = {1.2, 1.0};
  o.board.squares_x = 5;
  o.board.squares_y = 4;
  const sim::Preset p = sim::make_preset("paper-table1", o);
  const sim::SimulatedSession calib(p.sessions[0].spec);
  auto src = calib.frame_source();
  const CalibrationResult r = calibrate(*src, p.board);
  for (size_t c = 0; c < 2; ++c) {
    const Eigen::Isometry3d& truth = calib.spec().cameras[c].world_to_camera;
    const Eigen::Isometry3d& est = r.cameras[c].parameters.world_to_camera;
    EXPECT_LT(test::rotation_error_deg(est, truth), 0.1);
    EXPECT_LT(test::centre_error_mm(est, truth), 1.5);
  }
  EXPECT_NEAR(r.cameras[0].view_angle_deg, 35, 1);
}

// Nothing of the pose rests on the mattress: a pillow beside the board, or a
// camera that sees the board but no mattress, leaves it where it was.
TEST(Calibrate, PillowBesideTheBoardChangesNothing) {
  const Fixture& f = fixture();
  sim::SessionSpec spec = f.preset.sessions[0].spec;
  Roi pillow;  // 30 × 25 × 12 cm, 5 cm beyond the board's long side
  pillow.min = {0.47, -0.28, 0.0};
  pillow.max = {0.77, -0.03, 0.12};
  spec.scene.boxes.push_back(pillow);
  const sim::SimulatedSession calib(spec);
  auto src = calib.frame_source();
  const CalibrationResult r = calibrate(*src, f.preset.board);
  for (size_t c = 0; c < 2; ++c) {
    const Eigen::Isometry3d& truth = calib.spec().cameras[c].world_to_camera;
    EXPECT_LT(test::rotation_error_deg(r.cameras[c].parameters.world_to_camera, truth), 0.05);
    EXPECT_LT(test::centre_error_mm(r.cameras[c].parameters.world_to_camera, truth), 0.8);
  }
}

TEST(Calibrate, CameraThatSeesNoMattressChangesNothing) {
  const Fixture& f = fixture();
  std::vector<Frame> frames = f.calib_frames;
  // cam0's depth only on the board and 1 cm round it.
  const auto& K = f.calib->cameras()[0].intrinsics;
  const Eigen::Isometry3d cam_to_world = f.calib->spec().cameras[0].world_to_camera.inverse();
  const double W = f.preset.board.squares_x * f.preset.board.square_length_m,
               H = f.preset.board.squares_y * f.preset.board.square_length_m;
  std::vector<char> keep(static_cast<size_t>(K.width) * K.height, 0);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d d = cam_to_world.linear() * unproject(K, u, v);
      const Eigen::Vector3d C = cam_to_world.translation();
      if (d.z() >= 0) continue;
      const Eigen::Vector3d X = C + d * (-C.z() / d.z());
      keep[static_cast<size_t>(v) * K.width + u] =
          X.x() > -0.01 && X.x() < W + 0.01 && X.y() < 0.01 && X.y() > -H - 0.01;
    }
  for (auto& fr : frames)
    if (fr.camera == 0)
      for (size_t i = 0; i < fr.depth.mm.size(); ++i)
        if (!keep[i]) fr.depth.mm[i] = 0;
  auto src = make_memory_source(f.calib->cameras(), frames);
  const CalibrationResult r = calibrate(*src, f.preset.board);
  const Eigen::Isometry3d& truth = f.calib->spec().cameras[0].world_to_camera;
  EXPECT_LT(test::rotation_error_deg(r.cameras[0].parameters.world_to_camera, truth), 0.05);
  EXPECT_LT(test::centre_error_mm(r.cameras[0].parameters.world_to_camera, truth), 0.8);
}

TEST(Calibrate, BoardNotSeenNamesCameraFramesAndMarkers) {
  const Fixture& f = fixture();
  auto src = f.experiment->frame_source();  // the patient, no board
  test::expect_error([&] { calibrate(*src, f.preset.board); },
                     {"cam0", "board not found in any of", "frames", "DICT_4X4_50 markers"});
}

TEST(Calibrate, WrongDictionary) {
  const Fixture& f = fixture();
  Board wrong = f.preset.board;
  wrong.dictionary = "DICT_6X6_50";
  auto src = f.source();
  test::expect_error([&] { calibrate(*src, wrong); },
                     {"cam0", "board not found", "DICT_6X6_50", "board file"});
}

TEST(Calibrate, WrongBoardSize) {
  const Fixture& f = fixture();
  Board wrong = f.preset.board;
  wrong.square_length_m = 0.05;  // printed 0.06
  wrong.marker_length_m = 0.0375;
  auto src = f.source();
  test::expect_error([&] { calibrate(*src, wrong); },
                     {"cam0", "disagree on the board's size", "0.06"});
}

TEST(Calibrate, TooFewCorners) {
  const Fixture& f = fixture();
  CalibrationOptions o;
  o.min_corners = 30;  // the board has 24
  auto src = f.source();
  test::expect_error([&] { calibrate(*src, f.preset.board, o); },
                     {"cam0", "only 24 board corners", "30"});
}

TEST(Calibrate, CameraWithoutIr) {
  const Fixture& f = fixture();
  std::vector<Frame> frames = f.calib_frames;
  for (auto& fr : frames)
    if (fr.camera == 1) fr.ir.reset();
  auto src = make_memory_source(f.calib->cameras(), frames);
  test::expect_error([&] { calibrate(*src, f.preset.board); }, {"cam1", "no IR or colour images"});
}

TEST(Calibrate, CameraWithoutDepth) {
  const Fixture& f = fixture();
  std::vector<Frame> frames = f.calib_frames;
  for (auto& fr : frames)
    if (fr.camera == 0) std::fill(fr.depth.mm.begin(), fr.depth.mm.end(), 0);
  auto src = make_memory_source(f.calib->cameras(), frames);
  test::expect_error([&] { calibrate(*src, f.preset.board); }, {"cam0", "no depth on the board"});
  // Image-only calibration still works without depth.
  CalibrationOptions o;
  o.method = CalibrationMethod::Pnp;
  auto src2 = make_memory_source(f.calib->cameras(), frames);
  EXPECT_EQ(calibrate(*src2, f.preset.board, o).cameras.size(), 2u);
}

TEST(Calibrate, CalibratedCamerasAgreeOnTheBed) {
  const Fixture& f = fixture();
  auto src = f.source();
  const CalibrationResult r = calibrate(*src, f.preset.board);
  const OverlapStats ov = camera_overlap(r.mean_depth[0], r.cameras[0].parameters, r.mean_depth[1],
                                         r.cameras[1].parameters);
  EXPECT_GT(ov.pixels, 20000);
  EXPECT_LT(ov.rms_mm, 3.0);  // the sensors' own depth offsets differ by about a millimetre
}

}  // namespace
}  // namespace breathcam
