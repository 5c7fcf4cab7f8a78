#pragma once
/// Plain point clouds and triangle meshes passed between surface steps.
/// Units: metres, world frame (z up, mattress plane z = 0).
#include <Eigen/Core>

#include <vector>

namespace breathcam {

/// N points, and (when estimated) N unit normals; normals empty otherwise.
struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;
  size_t size() const { return points.size(); }
};

/// V vertices, T triangles (vertex indices, counter-clockwise seen from the
/// side the surface faces).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

}  // namespace breathcam
