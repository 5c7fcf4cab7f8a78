#include "calib/rigid_fit.h"

#include <random>

#include "test_util.h"

namespace breathcam {
namespace {

TEST(RigidFit, RecoversAKnownTransformExactly) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Isometry3d T = Eigen::Translation3d(0.3, -0.2, 1.1) *
                              Eigen::AngleAxisd(1.2, Eigen::Vector3d(0.3, -0.5, 0.8).normalized());
  std::vector<Eigen::Vector3d> a, b;
  for (int i = 0; i < 24; ++i) {
    a.emplace_back(u(rng), u(rng), 0.1 * u(rng));
    b.push_back(T * a.back());
  }
  const RigidFit fit = fit_rigid(a, b);
  EXPECT_LT((fit.transform.matrix() - T.matrix()).norm(), 1e-12);
  EXPECT_LT(fit.rms_m, 1e-12);
  EXPECT_NEAR(fit.scale, 1.0, 1e-12);
  // A shape 5 % too large: the similarity scale says so.
  for (auto& p : b) p = T * (1.05 * (T.inverse() * p));
  EXPECT_NEAR(fit_rigid(a, b).scale, 1.05, 1e-12);
}

TEST(RigidFit, NeedsThreePoints) {
  test::expect_error(
      [] {
        fit_rigid({{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {1, 0, 0}});
      },
      {"at least 3"});
}

}  // namespace
}  // namespace breathcam
