#include "io/pinhole.h"

namespace breathcam {

namespace {
Eigen::Vector2d distort(const std::array<double, 5>& k, double x, double y) {
  const double r2 = x * x + y * y;
  const double radial = 1 + k[0] * r2 + k[1] * r2 * r2 + k[4] * r2 * r2 * r2;
  return {x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x),
          y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y};
}
}  // namespace

Eigen::Vector3d unproject(const Intrinsics& in, double u, double v) {
  const double xd = (u - in.cx) / in.fx, yd = (v - in.cy) / in.fy;
  if (!in.distortion) return {xd, yd, 1.0};
  // Fixed-point inversion of the distortion, as cv::undistortPoints does.
  const auto& k = *in.distortion;
  double x = xd, y = yd;
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector2d d = distort(k, x, y);
    x -= d.x() - xd;
    y -= d.y() - yd;
  }
  return {x, y, 1.0};
}

Eigen::Vector2d project(const Intrinsics& in, const Eigen::Vector3d& p) {
  double x = p.x() / p.z(), y = p.y() / p.z();
  if (in.distortion) {
    const Eigen::Vector2d d = distort(*in.distortion, x, y);
    x = d.x();
    y = d.y();
  }
  return {in.fx * x + in.cx, in.fy * y + in.cy};
}

}  // namespace breathcam
