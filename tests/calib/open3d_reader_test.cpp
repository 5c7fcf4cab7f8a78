// Open3D's own reader (what open3d.io.read_pinhole_camera_parameters calls)
// reads a rig entry saved alone.
#include <open3d/camera/PinholeCameraParameters.h>
#include <open3d/io/IJsonConvertibleIO.h>

#include "io/camera_file.h"
#include "test_util.h"

namespace breathcam {
namespace {

TEST(Open3dReader, ReadsOurCameraParameters) {
  test::TempDir dir;
  CameraParameters c;
  c.intrinsics = {512, 424, 365.2, 364.8, 254.9, 209.3, std::nullopt};
  c.world_to_camera = Eigen::Translation3d(-0.04, -0.15, 1.21) *
                      Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.7, 0.2, -0.3).normalized());
  write_camera_parameters(dir / "cam0.json", c);
  open3d::camera::PinholeCameraParameters p;
  ASSERT_TRUE(open3d::io::ReadIJsonConvertible(dir / "cam0.json", p));
  EXPECT_LT((p.extrinsic_ - c.world_to_camera.matrix()).norm(), 1e-12);
  EXPECT_EQ(p.intrinsic_.width_, 512);
  EXPECT_EQ(p.intrinsic_.height_, 424);
  EXPECT_DOUBLE_EQ(p.intrinsic_.GetFocalLength().first, 365.2);
  EXPECT_DOUBLE_EQ(p.intrinsic_.GetFocalLength().second, 364.8);
  EXPECT_DOUBLE_EQ(p.intrinsic_.GetPrincipalPoint().first, 254.9);
  EXPECT_DOUBLE_EQ(p.intrinsic_.GetPrincipalPoint().second, 209.3);
}

}  // namespace
}  // namespace breathcam
