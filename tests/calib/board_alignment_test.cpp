#include "calib/board_alignment.h"

#include <cmath>

#include "pose_error.h"
#include "sim/presets.h"
#include "sim/simulation.h"
#include "test_util.h"

namespace breathcam {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct View {
  Intrinsics K;
  Eigen::Isometry3d truth;
  MeanImage image;
};

// The board session of an oblique, far rig (30° above the bed at 1.5 m, A1
// board): IR averaged over its frames, for one camera.
const View& oblique_view() {
  static const View v = [] {
    sim::PresetOptions o;
    o.experiments = {1};
    o.duration_s = 0.2;
    o.calib_duration_s = 0.3;
    o.rig.elevation_deg = 30;
    o.rig.distance_m = 1.5;
    o.board.square_length_m = 0.10;
    o.board.marker_length_m = 0.075;
    const sim::Preset p = sim::make_preset("paper-table1", o);
    const sim::SimulatedSession calib(p.sessions[0].spec);
    View view;
    view.K = calib.cameras()[0].intrinsics;
    view.truth = calib.spec().cameras[0].world_to_camera;
    view.image.width = view.K.width;
    view.image.height = view.K.height;
    view.image.values.assign(static_cast<size_t>(view.K.width) * view.K.height, 0.0f);
    int n = 0;
    for (auto src = calib.frame_source(); auto f = src->next();) {
      if (f->camera != 0) continue;
      for (size_t i = 0; i < view.image.values.size(); ++i)
        view.image.values[i] += f->ir->values[i];
      ++n;
    }
    for (float& g : view.image.values) g /= static_cast<float>(n);
    return view;
  }();
  return v;
}

Board a1_board() {
  Board b = sim::default_board();
  b.square_length_m = 0.10;
  b.marker_length_m = 0.075;
  return b;
}

// `truth` turned by `deg` about a tilted axis and its centre moved by `mm`.
Eigen::Isometry3d perturbed(const Eigen::Isometry3d& truth, double deg, double mm) {
  Eigen::Isometry3d T = truth;
  T.linear() =
      Eigen::AngleAxisd(deg * kPi / 180, Eigen::Vector3d(1, 2, 3).normalized()) * truth.linear();
  T.translation() = truth.translation() + Eigen::Vector3d(0.6, -0.5, 0.8).normalized() * mm / 1000;
  return T;
}

// Corners alone leave this camera 0.18° and 4.8 mm off (docs/calibration.md);
// the whole pattern brings a pose 0.3° and 5 mm off back to a few thousandths.
TEST(BoardAlignment, RecoversAnObliqueFarCamera) {
  const View& v = oblique_view();
  const Eigen::Isometry3d start = perturbed(v.truth, 0.3, 5);
  const BoardAlignment a = align_board(v.image, v.K, a1_board(), start);
  EXPECT_LT(test::rotation_error_deg(a.world_to_camera, v.truth), 0.02);
  EXPECT_LT(test::centre_error_mm(a.world_to_camera, v.truth), 0.6);
  EXPECT_NEAR(a.blur_sigma_px, 0.5, 0.05);  // the simulator's optics
  EXPECT_GT(a.contrast, 20);
  EXPECT_GT(a.pixels, 2000);
  // Its bounds are there and hold here.
  EXPECT_GT(a.rotation_bound_rad, 0);
  EXPECT_LE(test::rotation_error_deg(a.world_to_camera, v.truth),
            2 * a.rotation_bound_rad * 180 / kPi);
  EXPECT_LE(test::centre_error_mm(a.world_to_camera, v.truth), 2 * a.centre_bound_m * 1000);
  // The coarser refit only widens them, and leaves the pose as it was.
  BoardAlignmentOptions o;
  o.discretisation_check = false;
  const BoardAlignment b = align_board(v.image, v.K, a1_board(), start, o);
  EXPECT_LE(b.rotation_bound_rad, a.rotation_bound_rad);
  EXPECT_LE(b.centre_bound_m, a.centre_bound_m);
  EXPECT_LT(test::rotation_error_deg(a.world_to_camera, b.world_to_camera), 1e-6);
}

// Where the sensor clipped, the model does not hold: those pixels are left
// out, and the pose does not move for them.
TEST(BoardAlignment, SaturatedPixelsAreLeftOut) {
  const View& v = oblique_view();
  MeanImage clipped = v.image;
  clipped.saturated.assign(clipped.values.size(), 0);
  const float top = 45;  // below the white paper's level here
  for (size_t i = 0; i < clipped.values.size(); ++i)
    if (clipped.values[i] >= top) {
      clipped.values[i] = top;
      clipped.saturated[i] = 1;
    }
  const BoardAlignment a = align_board(clipped, v.K, a1_board(), perturbed(v.truth, 0.2, 3));
  EXPECT_LT(test::rotation_error_deg(a.world_to_camera, v.truth), 0.03);
  EXPECT_LT(test::centre_error_mm(a.world_to_camera, v.truth), 1.0);
  // Without the flags, the clipped whites pull the fit off.
  clipped.saturated.clear();
  const BoardAlignment b = align_board(clipped, v.K, a1_board(), perturbed(v.truth, 0.2, 3));
  EXPECT_GT(b.rms, 2 * a.rms);
}

TEST(BoardAlignment, BoardOutOfViewIsAClearError) {
  const View& v = oblique_view();
  Eigen::Isometry3d away = v.truth;
  away.linear() = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()) * v.truth.linear();
  test::expect_error([&] { align_board(v.image, v.K, a1_board(), away); },
                     {"board alignment", "pixels of the board are in view"});
}

TEST(BoardAlignment, ImageOfTheWrongSizeIsAClearError) {
  const View& v = oblique_view();
  MeanImage small = v.image;
  small.width = 100;
  test::expect_error([&] { align_board(small, v.K, a1_board(), v.truth); },
                     {"board alignment", "100×424", "512×424"});
}

}  // namespace
}  // namespace breathcam
