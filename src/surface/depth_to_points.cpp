#include "surface/depth_to_points.h"

#include <algorithm>
#include <cmath>

#include "io/error.h"
#include "io/pinhole.h"

namespace breathcam {

PointCloud depth_to_points(const DepthImage& depth, const CameraParameters& camera, const Roi& roi,
                           const DepthCorrection& corr, const DepthToPointsOptions& o) {
  const Intrinsics& K = camera.intrinsics;
  if (depth.width != K.width || depth.height != K.height)
    throw Error("depth_to_points: depth image is " + std::to_string(depth.width) + "×" +
                std::to_string(depth.height) + " but the camera is " + std::to_string(K.width) +
                "×" + std::to_string(K.height));
  const Eigen::Isometry3d cw = camera.world_to_camera.inverse();
  // Only pixels whose ray can meet the box: the box's projection (whole image if
  // the box reaches behind the camera).
  int u0 = K.width, v0 = K.height, u1 = -1, v1 = -1;
  bool whole = false;
  for (int k = 0; k < 8 && !whole; ++k) {
    const Eigen::Vector3d w(k & 1 ? roi.max.x() : roi.min.x(), k & 2 ? roi.max.y() : roi.min.y(),
                            k & 4 ? roi.max.z() : roi.min.z());
    const Eigen::Vector3d c = camera.world_to_camera * w;
    if (c.z() <= 0.05) {
      whole = true;
      break;
    }
    const Eigen::Vector2d q = project(K, c);
    u0 = std::min(u0, static_cast<int>(std::floor(q.x())) - 2);
    v0 = std::min(v0, static_cast<int>(std::floor(q.y())) - 2);
    u1 = std::max(u1, static_cast<int>(std::ceil(q.x())) + 2);
    v1 = std::max(v1, static_cast<int>(std::ceil(q.y())) + 2);
  }
  if (whole) u0 = 0, v0 = 0, u1 = K.width - 1, v1 = K.height - 1;
  u0 = std::max(u0, 0), v0 = std::max(v0, 0);
  u1 = std::min(u1, K.width - 1), v1 = std::min(v1, K.height - 1);

  // The radial coordinate of the correction: r² = 1 at the image corners.
  const double rx = 1 / std::max(K.cx, K.width - 1 - K.cx),
               ry = 1 / std::max(K.cy, K.height - 1 - K.cy);
  const int step_mm = static_cast<int>(std::lround(o.max_step_m * 1000));
  PointCloud out;
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const uint16_t mm = depth.at(u, v);
      if (!mm) continue;
      if (step_mm > 0) {
        bool edge = false;
        for (int dv = -1; dv <= 1 && !edge; ++dv)
          for (int du = -1; du <= 1 && !edge; ++du) {
            const int a = u + du, b = v + dv;
            if (a < 0 || b < 0 || a >= K.width || b >= K.height) continue;
            const int n = depth.at(a, b);
            edge = n && std::abs(n - static_cast<int>(mm)) > step_mm;
          }
        if (edge) continue;
      }
      const double ru = (u - K.cx) * rx, rv = (v - K.cy) * ry;
      const double z = (mm - corr.offset_mm - corr.radial_mm * 0.5 * (ru * ru + rv * rv)) * 1e-3;
      const Eigen::Vector3d p = cw * (unproject(K, u, v) * z);
      if ((p.array() >= roi.min.array()).all() && (p.array() <= roi.max.array()).all())
        out.points.push_back(p);
    }
  return out;
}

}  // namespace breathcam
