#include "io/pinhole.h"

#include <opencv2/calib3d.hpp>

#include "test_util.h"

namespace breathcam {
namespace {

Intrinsics kinect(bool distorted) {
  Intrinsics in{512, 424, 365.2, 364.7, 257.3, 205.9, std::nullopt};
  if (distorted) in.distortion = std::vector<double>{0.092, -0.27, 0.0011, -0.0007, 0.094};
  return in;
}

TEST(Pinhole, ProjectThenUnprojectIsIdentity) {
  for (bool distorted : {false, true}) {
    const Intrinsics in = kinect(distorted);
    for (double u : {0.0, 100.5, 256.0, 511.0})
      for (double v : {0.0, 212.25, 423.0}) {
        const Eigen::Vector3d ray = unproject(in, u, v);
        EXPECT_DOUBLE_EQ(ray.z(), 1.0);
        const Eigen::Vector2d q = project(in, ray * 1.7);
        EXPECT_NEAR(q.x(), u, 1e-6) << "distorted " << distorted;
        EXPECT_NEAR(q.y(), v, 1e-6) << "distorted " << distorted;
      }
  }
}

TEST(Pinhole, DistortionMatchesOpenCv) {
  const Intrinsics in = kinect(true);
  const cv::Mat K = (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
  const cv::Mat d(1, static_cast<int>(in.distortion->size()), CV_64F,
                  const_cast<double*>(in.distortion->data()));
  const std::vector<cv::Point3d> pts{{0.3, -0.2, 1.0}, {-0.5, 0.4, 1.3}, {0.01, 0.02, 0.9}};
  std::vector<cv::Point2d> cv_px;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, d, cv_px);
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d q = project(in, {pts[i].x, pts[i].y, pts[i].z});
    EXPECT_NEAR(q.x(), cv_px[i].x, 1e-9);
    EXPECT_NEAR(q.y(), cv_px[i].y, 1e-9);
  }
}

// The rational model (Azure Kinect, Orbbec Femto: k1–k6, p1, p2) and the
// thin prism (s1–s4), against cv::projectPoints, and back.
TEST(Pinhole, LongerOpenCvFormsMatchOpenCv) {
  Intrinsics in = kinect(false);
  for (const std::vector<double>& d :
       {std::vector<double>{0.54, -0.03, 0.0004, -0.0002, -0.0017, 0.88, 0.13, -0.01},
        std::vector<double>{0.09, -0.2, 0.001, -0.0007, 0.05, 0.02, -0.01, 0.003, 0.002, -0.001,
                            0.0015, 0.0005},
        std::vector<double>{0.09, -0.2, 0.001, -0.0007, 0.05, 0.02, -0.01, 0.003, 0.002, -0.001,
                            0.0015, 0.0005, 0, 0}}) {
    in.distortion = d;
    const cv::Mat K = (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
    const cv::Mat dm(1, static_cast<int>(d.size()), CV_64F, const_cast<double*>(d.data()));
    const std::vector<cv::Point3d> pts{{0.3, -0.2, 1.0}, {-0.5, 0.4, 1.3}, {0.01, 0.02, 0.9}};
    std::vector<cv::Point2d> cv_px;
    cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dm, cv_px);
    for (size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector2d q = project(in, {pts[i].x, pts[i].y, pts[i].z});
      EXPECT_NEAR(q.x(), cv_px[i].x, 1e-9) << d.size() << " coefficients";
      EXPECT_NEAR(q.y(), cv_px[i].y, 1e-9) << d.size() << " coefficients";
      const Eigen::Vector3d ray = unproject(in, q.x(), q.y());
      EXPECT_NEAR(ray.x(), pts[i].x / pts[i].z, 1e-9);
      EXPECT_NEAR(ray.y(), pts[i].y / pts[i].z, 1e-9);
    }
  }
}

TEST(Pinhole, NoDistortionIsThePlainModel) {
  const Intrinsics in = kinect(false);
  const Eigen::Vector3d r = unproject(in, 300, 100);
  EXPECT_DOUBLE_EQ(r.x(), (300 - in.cx) / in.fx);
  EXPECT_DOUBLE_EQ(r.y(), (100 - in.cy) / in.fy);
}

}  // namespace
}  // namespace breathcam
