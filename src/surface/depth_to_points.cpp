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
  // Only pixels whose ray can meet the box.
  const PixelBox box = project_box(camera, roi, 0.0);
  const int step_mm = static_cast<int>(std::lround(o.max_step_m * 1000));
  PointCloud out;
  for (int v = box.v0; v <= box.v1; ++v)
    for (int u = box.u0; u <= box.u1; ++u) {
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
      const double z = (mm - correction_mm(corr, K, u, v)) * 1e-3;
      const Eigen::Vector3d p = cw * (unproject(K, u, v) * z);
      if ((p.array() >= roi.min.array()).all() && (p.array() <= roi.max.array()).all())
        out.points.push_back(p);
    }
  return out;
}

}  // namespace breathcam
