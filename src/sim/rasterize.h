#pragma once
/// Z-buffer rasterisation of triangle meshes into a pinhole depth image.
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

#include "io/types.h"

namespace breathcam::sim {

/// What each pixel sees: depth along the optical axis and which face.
struct DepthRender {
  int width = 0, height = 0;
  std::vector<float> z;                  ///< metres along the optical axis; 0 = nothing hit
  std::vector<int32_t> face;             ///< index into `normals`/`materials`; -1 = nothing
  std::vector<Eigen::Vector3f> normals;  ///< per drawn face, unit, camera frame
  std::vector<uint8_t> materials;        ///< per drawn face

  void reset(int w, int h);
  /// Converts the working 1/z buffer into z; call once after the last rasterize().
  void finish();
};

/// Draws V (world) / F with camera pose T (world→camera) into out, keeping the
/// nearest surface. While drawing, out.z holds 1/z; call out.finish() after the last mesh. Faces
/// seen from behind are culled; faces crossing the near plane are clipped. Pixel (u, v) samples the
/// ray through its centre.
void rasterize(const std::vector<Eigen::Vector3d>& V, const std::vector<Eigen::Vector3i>& F,
               uint8_t material, const Eigen::Isometry3d& world_to_camera, const Intrinsics& in,
               DepthRender& out);

}  // namespace breathcam::sim
