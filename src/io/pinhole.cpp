#include "io/pinhole.h"

#include <algorithm>
#include <cmath>

namespace breathcam {

namespace {
// OpenCV's model (cv::projectPoints) without the tilt: radial k1–k3 over
// k4–k6 (the rational model), tangential p1, p2, thin prism s1–s4.
// Tilted sensors (τx, τy ≠ 0) are refused when the intrinsics are read.
Eigen::Vector2d distort(const std::vector<double>& d, double x, double y) {
  auto k = [&](size_t i) { return i < d.size() ? d[i] : 0.0; };
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial =
      (1 + k(0) * r2 + k(1) * r4 + k(4) * r6) / (1 + k(5) * r2 + k(6) * r4 + k(7) * r6);
  return {x * radial + 2 * k(2) * x * y + k(3) * (r2 + 2 * x * x) + k(8) * r2 + k(9) * r4,
          y * radial + k(2) * (r2 + 2 * y * y) + 2 * k(3) * x * y + k(10) * r2 + k(11) * r4};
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
    const double ex = d.x() - xd, ey = d.y() - yd;
    x -= ex;
    y -= ey;
    if (std::abs(ex) + std::abs(ey) < 1e-13) break;  // converged (about 10⁻¹⁰ px)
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

Eigen::Vector2d correction_xy(const Intrinsics& K, double u, double v) {
  return {(u - K.cx) / std::max(K.cx, K.width - 1 - K.cx),
          (v - K.cy) / std::max(K.cy, K.height - 1 - K.cy)};
}

double correction_r2(const Intrinsics& K, double u, double v) {
  return 0.5 * correction_xy(K, u, v).squaredNorm();
}

double correction_mm(const DepthCorrection& c, const Intrinsics& K, double u, double v) {
  const Eigen::Vector2d p = correction_xy(K, u, v);
  return c.offset_mm + c.radial_mm * 0.5 * p.squaredNorm() +
         correction_field_mm(c.field_mm, p.x(), p.y());
}

PixelBox project_box(const CameraParameters& cam, const Roi& b, double margin) {
  const Intrinsics& K = cam.intrinsics;
  PixelBox box{K.width, K.height, -1, -1};
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d w(k & 1 ? b.max.x() + margin : b.min.x() - margin,
                            k & 2 ? b.max.y() + margin : b.min.y() - margin,
                            k & 4 ? b.max.z() + margin : b.min.z() - margin);
    const Eigen::Vector3d c = cam.world_to_camera * w;
    if (c.z() <= 0.05) return {0, 0, K.width - 1, K.height - 1};
    const Eigen::Vector2d q = project(K, c);
    box.u0 = std::min(box.u0, static_cast<int>(std::floor(q.x())) - 1);
    box.v0 = std::min(box.v0, static_cast<int>(std::floor(q.y())) - 1);
    box.u1 = std::max(box.u1, static_cast<int>(std::ceil(q.x())) + 1);
    box.v1 = std::max(box.v1, static_cast<int>(std::ceil(q.y())) + 1);
  }
  box.u0 = std::clamp(box.u0, 0, K.width - 1);
  box.v0 = std::clamp(box.v0, 0, K.height - 1);
  box.u1 = std::clamp(box.u1, 0, K.width - 1);
  box.v1 = std::clamp(box.v1, 0, K.height - 1);
  return box;
}

}  // namespace breathcam
