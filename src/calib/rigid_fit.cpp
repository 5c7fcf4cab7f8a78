#include "calib/rigid_fit.h"

#include <Eigen/Dense>

#include "io/error.h"

namespace breathcam {

RigidFit fit_rigid(const std::vector<Eigen::Vector3d>& from,
                   const std::vector<Eigen::Vector3d>& to) {
  if (from.size() != to.size() || from.size() < 3)
    throw Error("rigid fit: need at least 3 corresponding points, got " +
                std::to_string(from.size()));
  Eigen::Matrix3Xd A(3, from.size()), B(3, to.size());
  for (size_t i = 0; i < from.size(); ++i) {
    A.col(i) = from[i];
    B.col(i) = to[i];
  }
  RigidFit fit;
  fit.transform.matrix() = Eigen::umeyama(A, B, false);
  const Eigen::Matrix4d sim = Eigen::umeyama(A, B, true);
  fit.scale = std::cbrt(sim.topLeftCorner<3, 3>().determinant());
  double sum = 0;
  for (size_t i = 0; i < from.size(); ++i) sum += (fit.transform * from[i] - to[i]).squaredNorm();
  fit.rms_m = std::sqrt(sum / from.size());
  return fit;
}

}  // namespace breathcam
