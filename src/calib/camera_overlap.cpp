#include "calib/camera_overlap.h"

#include <Eigen/Geometry>

#include <cmath>

#include "io/error.h"
#include "io/pinhole.h"

namespace breathcam {

void DepthAverager::add(const DepthImage& d) {
  if (sum_.empty()) {
    width_ = d.width;
    height_ = d.height;
    sum_.assign(d.mm.size(), 0.0);
    count_.assign(d.mm.size(), 0);
  }
  if (d.width != width_ || d.height != height_)
    throw Error("depth averager: frames of different sizes");
  for (size_t p = 0; p < d.mm.size(); ++p)
    if (d.mm[p]) {
      sum_[p] += d.mm[p];
      ++count_[p];
    }
}

MeanDepth DepthAverager::mean() const {
  MeanDepth m;
  m.width = width_;
  m.height = height_;
  m.m.assign(sum_.size(), 0.0f);
  for (size_t p = 0; p < sum_.size(); ++p)
    if (count_[p]) m.m[p] = static_cast<float>(sum_[p] / count_[p] / 1000.0);
  return m;
}

namespace {
bool near_edge(const MeanDepth& d, int u, int v) {
  const float z = d.at(u, v);
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du) {
      const int x = u + du, y = v + dv;
      if (x < 0 || y < 0 || x >= d.width || y >= d.height) return true;
      const float q = d.at(x, y);
      if (q == 0 || std::abs(q - z) > 0.01f) return true;
    }
  return false;
}
}  // namespace

OverlapStats camera_overlap(const MeanDepth& da, const CameraParameters& a, const MeanDepth& db,
                            const CameraParameters& b) {
  const Eigen::Isometry3d b_to_a = a.world_to_camera * b.world_to_camera.inverse();
  OverlapStats s;
  double sum = 0, sum2 = 0;
  for (int v = 1; v + 1 < db.height; ++v)
    for (int u = 1; u + 1 < db.width; ++u) {
      const float zb = db.at(u, v);
      if (zb == 0 || near_edge(db, u, v)) continue;
      const Eigen::Vector3d pa = b_to_a * (unproject(b.intrinsics, u, v) * zb);
      if (pa.z() <= 0) continue;
      const Eigen::Vector2d q = project(a.intrinsics, pa);
      const int u0 = static_cast<int>(std::floor(q.x())), v0 = static_cast<int>(std::floor(q.y()));
      if (u0 < 1 || v0 < 1 || u0 + 2 >= da.width || v0 + 2 >= da.height) continue;
      if (near_edge(da, u0, v0) || near_edge(da, u0 + 1, v0 + 1)) continue;
      const double fu = q.x() - u0, fv = q.y() - v0;
      const double za = (1 - fu) * (1 - fv) * da.at(u0, v0) + fu * (1 - fv) * da.at(u0 + 1, v0) +
                        (1 - fu) * fv * da.at(u0, v0 + 1) + fu * fv * da.at(u0 + 1, v0 + 1);
      const double e = (pa.z() - za) * 1000.0;
      if (std::abs(e) > 20) continue;
      sum += e;
      sum2 += e * e;
      ++s.pixels;
    }
  if (s.pixels > 0) {
    s.mean_mm = sum / s.pixels;
    s.rms_mm = std::sqrt(sum2 / s.pixels);
  }
  return s;
}

}  // namespace breathcam
