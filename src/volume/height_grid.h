#pragma once
/// A height field over the mattress plane z = 0: one height a cell.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "io/types.h"
#include "surface/point_cloud.h"

namespace breathcam {

/// Cells of `cell_m` × `cell_m` covering [x0, x0 + nx·cell) × [y0, y0 + ny·cell).
struct HeightGrid {
  double x0 = 0, y0 = 0, cell_m = 0.003;
  int nx = 0, ny = 0;
  std::vector<float> h;  ///< metres above the mattress; NaN = no data
  std::vector<float> w;  ///< weight of h (inverse variance, 1/m²); 0 = no data

  static HeightGrid covering(const Roi& roi, double cell_m);
  void clear();  ///< every cell back to "no data"
  size_t index(int i, int j) const { return static_cast<size_t>(j) * nx + i; }
};

/// Fills cells without data from the mean of their measured 4-neighbours, one
/// ring a pass, up to `passes` rings (weights stay 0: filled, not measured).
void fill_holes(HeightGrid& grid, int passes);

/// The grid's measured cells as points (cell centres at their heights), for viewing.
PointCloud height_grid_points(const HeightGrid& grid);
/// The grid as a surface (two triangles a square of four cells with heights), for viewing.
TriangleMesh height_grid_mesh(const HeightGrid& grid);

struct PixelBox;  // io/pinhole.h

namespace detail {
struct CameraRays;
/// Triangulates the depth image in the world frame (neighbouring pixels of
/// `box`, rays precomputed; no triangle across a depth step larger than
/// `max_step_m`) and draws it onto `grid` seen from above, keeping the topmost
/// surface in each cell. Only pixels whose point falls inside `roi` are used.
/// Each cell's weight is the inverse variance of the sensor's height there
/// (Kinect v2 axial model and incidence angle).
void depth_to_height_grid(const DepthImage& depth, const CameraRays& rays, const PixelBox& box,
                          const Roi& roi, const DepthCorrection& correction, double max_step_m,
                          HeightGrid& grid);
/// Draws triangle abc (world metres) onto `grid` seen from above: each cell
/// centre inside its x–y projection gets the triangle's height there if the
/// cell is empty or lower (the topmost surface wins), with `weight`.
void draw_from_above(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                     float weight, HeightGrid& grid);
}  // namespace detail

}  // namespace breathcam
