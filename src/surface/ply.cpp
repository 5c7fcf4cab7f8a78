#include "surface/ply.h"

#include <open3d/io/PointCloudIO.h>
#include <open3d/io/TriangleMeshIO.h>

#include "io/error.h"
#include "surface/detail/open3d_convert.h"

namespace breathcam {

void write_ply(const std::string& path, const PointCloud& cloud) {
  if (!open3d::io::WritePointCloud(path, detail::to_open3d(cloud)))
    throw Error(path + ": could not write the point cloud");
}

void write_ply(const std::string& path, const TriangleMesh& mesh) {
  auto m = detail::to_open3d(mesh);
  m.ComputeVertexNormals();
  if (!open3d::io::WriteTriangleMesh(path, m)) throw Error(path + ": could not write the mesh");
}

}  // namespace breathcam
