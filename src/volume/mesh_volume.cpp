#include "volume/mesh_volume.h"

#include "io/error.h"
#include "volume/heightfield_volume.h"

namespace breathcam {

double mesh_volume_above_plane_ml(const TriangleMesh& mesh, const Roi& roi,
                                  const MeshVolumeOptions& o, HeightGrid* out) {
  if (!(o.cell_m > 0)) throw Error("mesh volume: cell must be > 0");
  HeightGrid g = HeightGrid::covering(roi, o.cell_m);
  for (const Eigen::Vector3i& t : mesh.triangles)
    detail::draw_from_above(mesh.vertices[t[0]].cast<float>(), mesh.vertices[t[1]].cast<float>(),
                            mesh.vertices[t[2]].cast<float>(), 1.0f, g);
  fill_holes(g, o.hole_fill_cells);
  const double v = grid_volume_ml(g);
  if (out) *out = std::move(g);
  return v;
}

}  // namespace breathcam
