#include "surface/poisson_reconstruction.h"

#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/utility/Logging.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "io/error.h"
#include "surface/detail/open3d_convert.h"

namespace breathcam {

PoissonResult poisson_reconstruction(const PointCloud& cloud, const PoissonOptions& o) {
  if (cloud.normals.size() != cloud.points.size())
    throw Error("poisson: the cloud has no normals (estimate them first)");
  if (cloud.size() < 10)
    throw Error("poisson: need at least 10 points, got " + std::to_string(cloud.size()));
  if (o.depth < 1 || o.depth > 12) throw Error("poisson: depth must be 1…12");
  if (!(o.trim_spacings >= 0)) throw Error("poisson: trim_spacings must be ≥ 0");
  if (!(o.density_quantile >= 0 && o.density_quantile < 1))
    throw Error("poisson: density_quantile must be in [0, 1)");
  static std::once_flag quiet;  // Open3D's solver prints diagnostics at Info level
  std::call_once(
      quiet, [] { open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error); });
  const auto pc = detail::to_open3d(cloud);
  auto [mesh, density] = open3d::geometry::TriangleMesh::CreateFromPointCloudPoisson(
      pc, o.depth, 0.0f, static_cast<float>(o.scale), o.linear_fit, o.threads);
  PoissonResult r;
  r.untrimmed_vertices = static_cast<int>(mesh->vertices_.size());
  std::vector<bool> drop(mesh->vertices_.size(), false);
  if (o.density_quantile > 0 && density.size() == drop.size()) {
    std::vector<double> sorted = density;
    const size_t q = static_cast<size_t>(o.density_quantile * (sorted.size() - 1));
    std::nth_element(sorted.begin(), sorted.begin() + q, sorted.end());
    const double cut = sorted[q];
    for (size_t i = 0; i < density.size(); ++i) drop[i] = drop[i] || density[i] < cut;
  }
  if (o.trim_spacings > 0) {
    const open3d::geometry::KDTreeFlann tree(pc);
    std::vector<int> idx(2);
    std::vector<double> d2(2);
    std::vector<double> nn;
    nn.reserve(pc.points_.size());
    for (const auto& p : pc.points_)
      if (tree.SearchKNN(p, 2, idx, d2) == 2) nn.push_back(d2[1]);
    std::nth_element(nn.begin(), nn.begin() + nn.size() / 2, nn.end());
    r.spacing_m = std::sqrt(nn[nn.size() / 2]);
    const double limit2 = std::pow(o.trim_spacings * r.spacing_m, 2);
    for (size_t i = 0; i < mesh->vertices_.size(); ++i)
      if (tree.SearchKNN(mesh->vertices_[i], 1, idx, d2) == 1) drop[i] = drop[i] || d2[0] > limit2;
  }
  mesh->RemoveVerticesByMask(drop);
  r.mesh = detail::from_open3d(*mesh);
  return r;
}

}  // namespace breathcam
