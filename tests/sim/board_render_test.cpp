#include <cmath>
#include <cstdio>

#include "calib/board_geometry.h"
#include "calib/charuco_detect.h"
#include "sim/presets.h"
#include "sim/simulation.h"
#include "test_util.h"

namespace breathcam::sim {
namespace {

// OpenCV finds the board in the simulated IR image of each default camera,
// and its ChArUco corners sit where the true pose projects the known corners.
TEST(BoardRender, OpenCvDetectsCornersWhereTheyProject) {
  PresetOptions o;
  o.experiments = {1};
  const Preset p = make_preset("paper-table1", o);
  ASSERT_EQ(p.sessions[0].name, "calib");
  const SimulatedSession calib(p.sessions[0].spec);
  const auto corners_world = board_corners_world(p.board);
  for (int c = 0; c < static_cast<int>(calib.cameras().size()); ++c) {
    for (int64_t frame : {0, 7}) {
      const Frame f = calib.render(c, frame);
      ASSERT_TRUE(f.ir.has_value());
      const CharucoDetection d = detect_charuco(*f.ir, p.board);
      ASSERT_GE(d.markers, 15) << "camera " << c;
      ASSERT_GE(d.corners.size(), 20u) << "camera " << c;
      EXPECT_LE(d.rejected, 2) << "camera " << c;
      const SimCamera& cam = calib.spec().cameras[c];
      double worst = 0, sum2 = 0;
      for (size_t k = 0; k < d.corners.size(); ++k) {
        const Eigen::Vector3d pc = cam.world_to_camera * corners_world[d.ids[k]];
        const Eigen::Vector2d proj(cam.intrinsics.fx * pc.x() / pc.z() + cam.intrinsics.cx,
                                   cam.intrinsics.fy * pc.y() / pc.z() + cam.intrinsics.cy);
        const double e = (d.corners[k] - proj).norm();
        worst = std::max(worst, e);
        sum2 += e * e;
      }
      std::printf(
          "camera %d frame %lld: %d markers, %zu corners, %d rejected, corner error rms %.3f px, "
          "worst %.3f px\n",
          c, static_cast<long long>(frame), d.markers, d.corners.size(), d.rejected,
          std::sqrt(sum2 / d.corners.size()), worst);
      EXPECT_LT(worst, 0.5) << "camera " << c << " frame " << frame << ": " << d.corners.size()
                            << " corners (" << d.rejected << " rejected), rms "
                            << std::sqrt(sum2 / d.corners.size());
    }
  }
}

}  // namespace
}  // namespace breathcam::sim
