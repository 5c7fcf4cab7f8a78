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
  r.x_col.resize(K.width);
  r.y_row.resize(K.height);
  for (int u = 0; u < K.width; ++u) r.x_col[u] = static_cast<float>(correction_xy(K, u, 0).x());
  for (int v = 0; v < K.height; ++v) r.y_row[v] = static_cast<float>(correction_xy(K, 0, v).y());
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const size_t p = static_cast<size_t>(v) * K.width + u;
      r.ray[p] = (cw.linear() * unproject(K, u, v)).cast<float>();
      r.half_r2[p] = static_cast<float>(correction_r2(K, u, v));
    }
  return r;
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
