#pragma once
/// Procrustes (Kabsch/Umeyama) fit of corresponding 3D points, as in the paper's eq. 2–3.
#include <Eigen/Geometry>

#include <vector>

namespace breathcam {

struct RigidFit {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();  ///< maps `from` onto `to`
  double rms_m = 0;  ///< RMS distance after the fit, metres
  double scale = 1;  ///< best similarity scale (1 = shapes of the same size), for checks
};

/// Rotation and translation minimising Σ|R·from_i + t − to_i|² (centroids,
/// SVD, translation: the paper's four steps). Needs ≥ 3 non-collinear pairs.
RigidFit fit_rigid(const std::vector<Eigen::Vector3d>& from,
                   const std::vector<Eigen::Vector3d>& to);

}  // namespace breathcam
