#pragma once
// How far an estimated camera pose is from the true one (calib tests).
#include <Eigen/Geometry>

namespace breathcam::test {

/// Angle of the rotation between the two poses, degrees.
inline double rotation_error_deg(const Eigen::Isometry3d& est, const Eigen::Isometry3d& truth) {
  return Eigen::AngleAxisd(est.linear() * truth.linear().transpose()).angle() * 180 /
         3.14159265358979323846;
}

/// Distance between the two camera centres, mm.
inline double centre_error_mm(const Eigen::Isometry3d& est, const Eigen::Isometry3d& truth) {
  return (est.inverse().translation() - truth.inverse().translation()).norm() * 1000;
}

}  // namespace breathcam::test
