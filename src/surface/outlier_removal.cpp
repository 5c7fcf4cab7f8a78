#include "surface/outlier_removal.h"

#include "io/error.h"
#include "surface/detail/open3d_convert.h"

namespace breathcam {

PointCloud remove_statistical_outliers(const PointCloud& cloud, const OutlierRemovalOptions& o) {
  if (o.neighbours < 2 || !(o.std_ratio > 0))
    throw Error("outlier removal: neighbours must be ≥ 2 and std_ratio > 0");
  if (cloud.size() <= static_cast<size_t>(o.neighbours)) return cloud;
  const auto [kept, index] =
      detail::to_open3d(cloud).RemoveStatisticalOutliers(o.neighbours, o.std_ratio);
  return detail::from_open3d(*kept);
}

}  // namespace breathcam
