#pragma once
/// Depth image → world-frame points inside a box.
#include "io/types.h"
#include "surface/point_cloud.h"

namespace breathcam {

struct DepthToPointsOptions {
  /// Drop pixels whose depth differs from a neighbour's (8-neighbourhood) by
  /// more than this, m: depth discontinuities, where time-of-flight sensors
  /// return "flying pixels" between the near and the far surface. 0: keep all.
  double max_step_m = 0.02;
};

/// Unprojects every pixel with depth (corrected by `correction`) through the
/// camera's intrinsics (distortion included) and pose, keeping the points
/// inside `roi`. Returns M ≤ width·height points, metres, world frame.
PointCloud depth_to_points(const DepthImage& depth, const CameraParameters& camera, const Roi& roi,
                           const DepthCorrection& correction = {},
                           const DepthToPointsOptions& options = {});

}  // namespace breathcam
