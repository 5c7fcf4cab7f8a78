#include "volume/camera_rays.h"

#include <algorithm>
#include <cmath>

#include "io/error.h"
#include "io/pinhole.h"

namespace breathcam::detail {

CameraRays camera_rays(const CameraParameters& cam) {
  const Intrinsics& K = cam.intrinsics;
  CameraRays r;
  r.width = K.width;
  r.height = K.height;
  const Eigen::Isometry3d cw = cam.world_to_camera.inverse();
  r.centre = cw.translation();
  r.ray.resize(static_cast<size_t>(K.width) * K.height);
  r.half_r2.resize(r.ray.size());
  const double rx = 1 / std::max(K.cx, K.width - 1 - K.cx),
               ry = 1 / std::max(K.cy, K.height - 1 - K.cy);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const size_t p = static_cast<size_t>(v) * K.width + u;
      r.ray[p] = (cw.linear() * unproject(K, u, v)).cast<float>();
      const double du = (u - K.cx) * rx, dv = (v - K.cy) * ry;
      r.half_r2[p] = static_cast<float>(0.5 * (du * du + dv * dv));
    }
  return r;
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

std::vector<CameraParameters> rig_cameras(const std::vector<CameraInfo>& cameras, const Rig& rig) {
  std::vector<CameraParameters> out;
  for (const CameraInfo& c : cameras) {
    auto it = rig.cameras.find(c.name);
    if (it == rig.cameras.end())
      throw Error("rig has no camera \"" + c.name +
                  "\" of the session; calibrate with this session's cameras");
    const Intrinsics& a = it->second.intrinsics;
    if (a.width != c.intrinsics.width || a.height != c.intrinsics.height)
      throw Error(c.name + ": the rig's intrinsics are " + std::to_string(a.width) + "×" +
                  std::to_string(a.height) + " but the session's frames are " +
                  std::to_string(c.intrinsics.width) + "×" + std::to_string(c.intrinsics.height));
    out.push_back(it->second);
  }
  return out;
}

}  // namespace breathcam::detail
