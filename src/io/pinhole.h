#pragma once
/// Pinhole camera model with OpenCV's radial–tangential distortion.
#include <Eigen/Core>

#include "io/types.h"

namespace breathcam {

/// Pixel (u, v) → the point (x, y, 1) on the normalised image plane whose
/// distorted projection is (u, v). Without distortion: ((u−cx)/fx, (v−cy)/fy, 1).
Eigen::Vector3d unproject(const Intrinsics& in, double u, double v);

/// Camera-frame point → pixel (u, v), distortion included. p.z() must be > 0.
Eigen::Vector2d project(const Intrinsics& in, const Eigen::Vector3d& p);

}  // namespace breathcam
