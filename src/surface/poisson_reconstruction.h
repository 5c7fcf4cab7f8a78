#pragma once
/// Screened Poisson surface reconstruction (Kazhdan & Hoppe 2013; Open3D's
/// implementation), trimmed to where the points are.
#include "surface/point_cloud.h"

namespace breathcam {

struct PoissonOptions {
  int depth =
      7;  ///< octree depth: 2.8 mm cells on an infant ROI, about the point spacing (docs/volume.md)
  double scale = 1.1;       ///< reconstruction cube / points' bounding cube
  bool linear_fit = false;  ///< place iso-vertices by linear interpolation
  /// Trim (Poisson closes the surface far from the data, and balloons over
  /// parts no camera sees): drop vertices farther from every input point than
  /// this many times the cloud's median point spacing. 0: off.
  double trim_spacings = 2.0;
  /// Also drop vertices whose density (Open3D's count of points behind each
  /// vertex) is below this quantile of all vertices' densities. 0: off — see
  /// docs/volume.md for why distance, not density, is the default.
  double density_quantile = 0.0;
  int threads = 1;  ///< Open3D's solver threads (−1: all cores)
};

struct PoissonResult {
  TriangleMesh mesh;  ///< trimmed, oriented like the input normals
  int untrimmed_vertices = 0;
  double spacing_m = 0;  ///< median distance between neighbouring input points
};

/// `cloud` needs oriented normals (estimate_oriented_normals).
PoissonResult poisson_reconstruction(const PointCloud& cloud, const PoissonOptions& options = {});

}  // namespace breathcam
