#pragma once
// Internal to volume: per-camera world-frame pixel rays and the pixel box a
// world box projects to, cached because every frame needs them.
#include <Eigen/Core>

#include <vector>

#include "io/frame_source.h"
#include "io/types.h"

namespace breathcam::detail {

/// World-frame ray (camera centre + depth·ray = point, depth in metres along
/// the optical axis) and r² (radial coordinate, 1 at the image corners, halved)
/// of every pixel of one camera.
struct CameraRays {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3f> ray;  ///< row-major, width·height
  std::vector<float> half_r2;
  int width = 0, height = 0;
};
CameraRays camera_rays(const CameraParameters& camera);

/// Pixel box [u0, u1] × [v0, v1] that holds the projection of a world box
/// (grown by `margin_m`), clipped to the image; the whole image if any corner
/// lies behind the camera.
struct PixelBox {
  int u0 = 0, v0 = 0, u1 = -1, v1 = -1;
};
PixelBox project_box(const CameraParameters& camera, const Roi& box, double margin_m);

/// The rig's parameters of each of a source's cameras, in the source's order.
/// Throws Error when the rig lacks one of them or its image size differs.
std::vector<CameraParameters> rig_cameras(const std::vector<CameraInfo>& cameras, const Rig& rig);

}  // namespace breathcam::detail
