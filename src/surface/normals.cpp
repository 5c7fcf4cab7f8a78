#include "surface/normals.h"

#include <algorithm>

#include "io/error.h"
#include "surface/detail/open3d_convert.h"

namespace breathcam {

PointCloud estimate_oriented_normals(const PointCloud& cloud, const NormalOptions& o) {
  if (o.neighbours < 3 || o.orient_neighbours < 2)
    throw Error("normals: neighbours must be ≥ 3 and orient_neighbours ≥ 2");
  if (cloud.size() < 3)
    throw Error("normals: need at least 3 points, got " + std::to_string(cloud.size()));
  auto pc = detail::to_open3d(cloud);
  pc.normals_.clear();
  pc.EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(o.neighbours));
  pc.OrientNormalsConsistentTangentPlane(o.orient_neighbours);
  // The propagation fixes relative signs; the topmost point decides the global one.
  const auto top = std::max_element(pc.points_.begin(), pc.points_.end(),
                                    [](const auto& a, const auto& b) { return a.z() < b.z(); }) -
                   pc.points_.begin();
  if (pc.normals_[top].z() < 0)
    for (auto& n : pc.normals_) n = -n;
  return detail::from_open3d(pc);
}

}  // namespace breathcam
