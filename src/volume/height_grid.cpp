#include "volume/height_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/pinhole.h"
#include "io/sensor_noise.h"
#include "volume/camera_rays.h"

namespace breathcam {

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kHalfPiF = 1.57079632679489661923f;
}  // namespace

HeightGrid HeightGrid::covering(const Roi& roi, double cell_m) {
  HeightGrid g;
  g.cell_m = cell_m;
  g.x0 = roi.min.x();
  g.y0 = roi.min.y();
  g.nx = std::max(1, static_cast<int>(std::ceil((roi.max.x() - roi.min.x()) / cell_m)));
  g.ny = std::max(1, static_cast<int>(std::ceil((roi.max.y() - roi.min.y()) / cell_m)));
  g.clear();
  return g;
}

void HeightGrid::clear() {
  h.assign(static_cast<size_t>(nx) * ny, kNaN);
  w.assign(static_cast<size_t>(nx) * ny, 0.0f);
}

void fill_holes(HeightGrid& g, int passes) {
  std::vector<float> next;
  for (int pass = 0; pass < passes; ++pass) {
    next = g.h;
    bool changed = false;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const size_t k = g.index(i, j);
        if (!std::isnan(g.h[k])) continue;
        float sum = 0;
        int n = 0;
        const int di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1};
        for (int q = 0; q < 4; ++q) {
          const int a = i + di[q], b = j + dj[q];
          if (a < 0 || b < 0 || a >= g.nx || b >= g.ny) continue;
          const float h = g.h[g.index(a, b)];
          if (!std::isnan(h)) {
            sum += h;
            ++n;
          }
        }
        if (n) {
          next[k] = sum / n;
          changed = true;
        }
      }
    g.h.swap(next);
    if (!changed) break;
  }
}

PointCloud height_grid_points(const HeightGrid& g) {
  PointCloud c;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const size_t k = g.index(i, j);
      if (g.w[k] > 0 && !std::isnan(g.h[k]))
        c.points.emplace_back(g.x0 + (i + 0.5) * g.cell_m, g.y0 + (j + 0.5) * g.cell_m, g.h[k]);
    }
  return c;
}

TriangleMesh height_grid_mesh(const HeightGrid& g) {
  TriangleMesh m;
  std::vector<int> id(g.h.size(), -1);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const size_t k = g.index(i, j);
      if (std::isnan(g.h[k])) continue;
      id[k] = static_cast<int>(m.vertices.size());
      m.vertices.emplace_back(g.x0 + (i + 0.5) * g.cell_m, g.y0 + (j + 0.5) * g.cell_m, g.h[k]);
    }
  for (int j = 0; j + 1 < g.ny; ++j)
    for (int i = 0; i + 1 < g.nx; ++i) {
      const int a = id[g.index(i, j)], b = id[g.index(i + 1, j)], c = id[g.index(i, j + 1)],
                d = id[g.index(i + 1, j + 1)];
      if (a < 0 || b < 0 || c < 0 || d < 0) continue;
      m.triangles.emplace_back(a, b, d);  // counter-clockwise from above
      m.triangles.emplace_back(a, d, c);
    }
  return m;
}

void detail::draw_from_above(const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                             const Eigen::Vector3f& c, float weight, HeightGrid& grid) {
  const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
  if (std::abs(det) < 1e-14) return;
  const double xmin = std::min({a.x(), b.x(), c.x()}), xmax = std::max({a.x(), b.x(), c.x()});
  const double ymin = std::min({a.y(), b.y(), c.y()}), ymax = std::max({a.y(), b.y(), c.y()});
  const int i0 = std::max(0, static_cast<int>(std::ceil((xmin - grid.x0) / grid.cell_m - 0.5)));
  const int i1 =
      std::min(grid.nx - 1, static_cast<int>(std::floor((xmax - grid.x0) / grid.cell_m - 0.5)));
  const int j0 = std::max(0, static_cast<int>(std::ceil((ymin - grid.y0) / grid.cell_m - 0.5)));
  const int j1 =
      std::min(grid.ny - 1, static_cast<int>(std::floor((ymax - grid.y0) / grid.cell_m - 0.5)));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const double px = grid.x0 + (i + 0.5) * grid.cell_m, py = grid.y0 + (j + 0.5) * grid.cell_m;
      const double l1 = ((px - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (py - a.y())) / det;
      const double l2 = ((b.x() - a.x()) * (py - a.y()) - (px - a.x()) * (b.y() - a.y())) / det;
      if (l1 < -1e-9 || l2 < -1e-9 || l1 + l2 > 1 + 1e-9) continue;
      const float z = static_cast<float>(a.z() + l1 * (b.z() - a.z()) + l2 * (c.z() - a.z()));
      const size_t k = grid.index(i, j);
      if (!(grid.w[k] > 0) || z > grid.h[k]) {
        grid.h[k] = z;
        grid.w[k] = weight;
      }
    }
}

void detail::depth_to_height_grid(const DepthImage& depth, const CameraRays& rays,
                                  const PixelBox& box, const Roi& roi, const DepthCorrection& corr,
                                  double max_step_m, HeightGrid& grid) {
  const int W = depth.width;
  const Eigen::Vector3d C = rays.centre;
  // Buffers cover the box only: index (v − v0)·BW + (u − u0).
  const int BW = box.u1 - box.u0 + 1, BH = box.v1 - box.v0 + 1;
  if (BW <= 1 || BH <= 1) return;
  // World points of the box's pixels (NaN where there is no depth or it lies outside the ROI's
  // box).
  thread_local std::vector<Eigen::Vector3f> P;
  thread_local std::vector<float> zc;
  P.assign(static_cast<size_t>(BW) * BH, Eigen::Vector3f::Constant(kNaN));
  zc.assign(static_cast<size_t>(BW) * BH, 0.0f);
  const Eigen::Vector3f lo = (roi.min - Eigen::Vector3d::Constant(0.01)).cast<float>();
  const Eigen::Vector3f hi = (roi.max + Eigen::Vector3d::Constant(0.01)).cast<float>();
  const Eigen::Vector3f Cf = C.cast<float>();
  const float off = static_cast<float>(corr.offset_mm), rad = static_cast<float>(corr.radial_mm);
  const bool field =
      std::any_of(corr.field_mm.begin(), corr.field_mm.end(), [](double c) { return c != 0; });
  thread_local std::vector<float> field_row;  // the smooth field along this row, mm
  field_row.assign(BW, 0.0f);
  for (int v = box.v0; v <= box.v1; ++v) {
    if (field)
      for (int u = box.u0; u <= box.u1; ++u)
        field_row[u - box.u0] =
            static_cast<float>(correction_field_mm(corr.field_mm, rays.x_col[u], rays.y_row[v]));
    for (int u = box.u0; u <= box.u1; ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      const uint16_t mm = depth.mm[p];
      if (!mm) continue;
      const float z = (mm - off - rad * rays.half_r2[p] - field_row[u - box.u0]) * 0.001f;
      const Eigen::Vector3f w = Cf + rays.ray[p] * z;
      if ((w.array() < lo.array()).any() || (w.array() > hi.array()).any()) continue;
      const size_t b = static_cast<size_t>(v - box.v0) * BW + (u - box.u0);
      P[b] = w;
      zc[b] = z;
    }
  }

  const float step = static_cast<float>(max_step_m);
  for (int v = 0; v + 1 < BH; ++v)
    for (int u = 0; u + 1 < BW; ++u) {
      const size_t p00 = static_cast<size_t>(v) * BW + u, p10 = p00 + 1, p01 = p00 + BW,
                   p11 = p01 + 1;
      const float z00 = zc[p00], z10 = zc[p10], z01 = zc[p01], z11 = zc[p11];
      if (z00 == 0 || z10 == 0 || z01 == 0 || z11 == 0) continue;
      if (std::isnan(P[p00].x()) || std::isnan(P[p10].x()) || std::isnan(P[p01].x()) ||
          std::isnan(P[p11].x()))
        continue;
      const float zmax = std::max({z00, z10, z01, z11}), zmin = std::min({z00, z10, z01, z11});
      if (zmax - zmin > step) continue;  // a depth discontinuity, not a surface
      // Weight: inverse variance of a height measured along this camera's rays
      // (Fankhauser axial σ at the incidence of the quad's surface).
      const Eigen::Vector3f n = (P[p10] - P[p00]).cross(P[p01] - P[p00]);
      const Eigen::Vector3f ray = (P[p00] - Cf).normalized();
      const float cos_t = std::min(1.0f, std::abs(n.normalized().dot(ray)));
      // acos by Abramowitz & Stegun 4.4.45 (|error| < 7e-5 rad), no libm call.
      const float x = std::max(cos_t, 0.05f);
      const float th =
          std::sqrt(1 - x) * (1.5707288f + x * (-0.2121144f + x * (0.0742610f - 0.0187293f * x)));
      const float g = th / (kHalfPiF - th);
      const float sigma_mm = kinect_axial_sigma_mm(zmax, g * g);
      // A depth error σ moves the point along the ray; its height error is σ·|ray_z|.
      const float sigma_h = sigma_mm * 0.001f * std::abs(ray.z()) + 1e-4f;
      const float weight = cos_t / (sigma_h * sigma_h);
      // Two triangles a pixel quad, drawn from above.
      detail::draw_from_above(P[p00], P[p10], P[p11], weight, grid);
      detail::draw_from_above(P[p00], P[p11], P[p01], weight, grid);
    }
}

}  // namespace breathcam
