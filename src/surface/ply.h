#pragma once
/// PLY files a person can open in CloudCompare or MeshLab (Open3D's writer).
#include <string>

#include "surface/point_cloud.h"

namespace breathcam {

/// Binary PLY; normals included when the cloud has them. Throws on failure.
void write_ply(const std::string& path, const PointCloud& cloud);
void write_ply(const std::string& path, const TriangleMesh& mesh);

}  // namespace breathcam
