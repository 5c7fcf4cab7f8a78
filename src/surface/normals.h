#pragma once
/// Surface normals of a point cloud, oriented consistently by the minimum
/// spanning tree method (Hoppe et al. 1992; Open3D's implementation) and
/// pointing up, away from the bed.
#include "surface/point_cloud.h"

namespace breathcam {

struct NormalOptions {
  int neighbours = 30;         ///< k of the local plane fit (Open3D's default)
  int orient_neighbours = 10;  ///< k of the graph the orientation propagates over
};

/// Returns `cloud` with unit normals: the normal of the plane fitted to each
/// point's neighbours, signs made consistent along a minimum spanning tree and
/// chosen so that the topmost point's normal points up (+z) — the paper's rule.
PointCloud estimate_oriented_normals(const PointCloud& cloud, const NormalOptions& options = {});

}  // namespace breathcam
