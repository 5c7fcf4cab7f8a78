#include "calib/calibrate.h"

#include <cmath>

#include "io/frame_source.h"
#include "sim/presets.h"
#include "sim/simulation.h"
#include "test_util.h"

namespace breathcam {
namespace {

constexpr double kPi = 3.14159265358979323846;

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
    const double rot_deg =
        Eigen::AngleAxisd(est.linear() * truth.linear().transpose()).angle() * 180 / kPi;
    const double centre_mm =
        (est.inverse().translation() - truth.inverse().translation()).norm() * 1000;
    EXPECT_LT(rot_deg, 0.2) << cam.name;
    EXPECT_LT(centre_mm, 2.0) << cam.name;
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
  for (CalibrationMethod m :
       {CalibrationMethod::Combined, CalibrationMethod::Depth, CalibrationMethod::Pnp}) {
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
