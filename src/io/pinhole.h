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

/// r² of DepthCorrection at pixel (u, v): ((u−cx)/rx)² + ((v−cy)/ry)² halved,
/// rx and ry the largest distances from the principal point to the image's
/// edges, so r² = 1 at the image corners.
double correction_r2(const Intrinsics& in, double u, double v);

/// x = (u − cx)/rx, y = (v − cy)/ry of DepthCorrection (|x|, |y| ≤ 1).
Eigen::Vector2d correction_xy(const Intrinsics& in, double u, double v);

/// DepthCorrection's smooth field Σₖ field_mm[k]·mₖ(x, y), mm (the offset and
/// radial term left out).
inline double correction_field_mm(const std::array<double, 8>& c, double x, double y) {
  return c[1] * y + c[7] * y * y * y + x * (c[0] + c[3] * y + c[6] * y * y) +
         x * x * (c[2] + c[5] * y) + c[4] * x * x * x;
}

/// The whole shift of DepthCorrection at pixel (u, v), mm.
double correction_mm(const DepthCorrection& c, const Intrinsics& in, double u, double v);

/// Pixel box [u0, u1] × [v0, v1] that holds the projection of a world box
/// (grown by `margin_m`), clipped to the image; the whole image if any corner
/// lies behind the camera.
struct PixelBox {
  int u0 = 0, v0 = 0, u1 = -1, v1 = -1;
};
PixelBox project_box(const CameraParameters& camera, const Roi& box, double margin_m);

}  // namespace breathcam
