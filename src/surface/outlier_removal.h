#pragma once
/// Statistical Outlier Removal (PCL's filter, the paper's choice; Open3D's implementation).
#include "surface/point_cloud.h"

namespace breathcam {

struct OutlierRemovalOptions {
  int neighbours = 50;  ///< k: mean distance to the k nearest neighbours (PCL's tutorial value)
  /// Drop points whose mean distance exceeds mean + std_ratio·σ. PCL's tutorial
  /// uses 1.0, which drops about 13 % of a clean depth cloud: the sparse, steep
  /// sides of the torso, which Poisson then has to guess (docs/volume.md).
  double std_ratio = 2.0;
};

/// Keeps the points whose mean distance to their `neighbours` nearest
/// neighbours is within mean + std_ratio·σ of all points' mean distances.
/// Normals, if any, follow their points.
PointCloud remove_statistical_outliers(const PointCloud& cloud,
                                       const OutlierRemovalOptions& options = {});

}  // namespace breathcam
