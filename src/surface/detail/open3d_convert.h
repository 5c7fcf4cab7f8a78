#pragma once
// Internal to surface: copies between breathcam's plain clouds/meshes and Open3D's.
#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>

#include "surface/point_cloud.h"

namespace breathcam::detail {

inline open3d::geometry::PointCloud to_open3d(const PointCloud& c) {
  open3d::geometry::PointCloud o;
  o.points_ = c.points;
  o.normals_ = c.normals;
  return o;
}

inline PointCloud from_open3d(const open3d::geometry::PointCloud& o) {
  return PointCloud{o.points_, o.normals_};
}

inline open3d::geometry::TriangleMesh to_open3d(const TriangleMesh& m) {
  open3d::geometry::TriangleMesh o;
  o.vertices_ = m.vertices;
  o.triangles_ = m.triangles;
  return o;
}

inline TriangleMesh from_open3d(const open3d::geometry::TriangleMesh& o) {
  return TriangleMesh{o.vertices_, o.triangles_};
}

}  // namespace breathcam::detail
