#pragma once
/// Volume between a surface mesh and the reference plane z = 0.
#include "io/types.h"
#include "surface/point_cloud.h"
#include "volume/height_grid.h"

namespace breathcam {

struct MeshVolumeOptions {
  double cell_m = 0.001;  ///< grid cell side, m: a midpoint rule, error ∝ cell² on smooth surfaces
  int hole_fill_cells = 200;  ///< fill uncovered cells (trimmed parts) up to this far from the mesh
};

/// Closes `mesh` against z = 0 seen from above: the solid under its topmost
/// surface, with vertical walls at its edges, inside the ROI's x–y rectangle.
/// The mesh is drawn from above onto a grid (the topmost surface wins, so a
/// Poisson surface's closing underside and overhangs do not count twice),
/// cells it leaves uncovered are filled from their neighbours, and height ×
/// area is summed. Returns mL; parts below z = 0 count negative.
double mesh_volume_above_plane_ml(const TriangleMesh& mesh, const Roi& roi,
                                  const MeshVolumeOptions& options = {},
                                  HeightGrid* grid = nullptr);

}  // namespace breathcam
