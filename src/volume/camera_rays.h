#pragma once
// Internal to volume: per-camera world-frame pixel rays (cached because every
// frame needs them), and the rig's parameters of a source's cameras.
#include <Eigen/Core>

#include <vector>

#include "io/frame_source.h"
#include "io/pinhole.h"
#include "io/types.h"

namespace breathcam::detail {

/// World-frame ray (camera centre + depth·ray = point, depth in metres along
/// the optical axis) and r² (radial coordinate, 1 at the image corners, halved)
/// of every pixel of one camera.
struct CameraRays {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3f> ray;  ///< row-major, width·height
  std::vector<float> half_r2;
  /// DepthCorrection's x of every column and y of every row.
  std::vector<float> x_col, y_row;
  int width = 0, height = 0;
};
CameraRays camera_rays(const CameraParameters& camera);

/// The rig's parameters of each of a source's cameras, in the source's order.
/// Throws Error when the rig lacks one of them or its image size differs.
std::vector<CameraParameters> rig_cameras(const std::vector<CameraInfo>& cameras, const Rig& rig);

}  // namespace breathcam::detail
