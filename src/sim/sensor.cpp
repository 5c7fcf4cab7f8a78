#include "sim/sensor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "io/sensor_noise.h"
#include "sim/rng.h"

namespace breathcam::sim {

namespace {
constexpr double kHalfPi = 1.57079632679489661923;

// θ²/(π/2 − θ)² tabulated over cos θ, linearly interpolated.
class GrazingTable {
 public:
  GrazingTable() {
    for (int i = 0; i <= kN; ++i) {
      const double c = std::max(static_cast<double>(i) / kN, 1e-3);
      const double th = std::acos(c);
      t_[i] = static_cast<float>(kinect_incidence_term(th));
    }
  }
  float operator()(float c) const {
    const float x = std::clamp(c, 0.0f, 1.0f) * kN;
    const int i = std::min(static_cast<int>(x), kN - 1);
    const float f = x - i;
    return t_[i] + f * (t_[i + 1] - t_[i]);
  }

 private:
  static constexpr int kN = 4096;
  std::array<float, kN + 1> t_{};
};
// 1/|(x, y, 1)| of every pixel ray, cached for the last intrinsics seen by this thread.
const float* ray_inv_norms(const Intrinsics& in) {
  // One table per camera this thread renders (frames of several cameras interleave).
  struct Entry {
    Intrinsics key;
    std::vector<float> table;
  };
  thread_local std::vector<Entry> cache;
  for (const Entry& e : cache)
    if (e.key.width == in.width && e.key.height == in.height && e.key.fx == in.fx &&
        e.key.fy == in.fy && e.key.cx == in.cx && e.key.cy == in.cy)
      return e.table.data();
  if (cache.size() >= 16) cache.erase(cache.begin());
  Entry e{in, std::vector<float>(static_cast<size_t>(in.width) * in.height)};
  for (int v = 0; v < in.height; ++v)
    for (int u = 0; u < in.width; ++u) {
      const double x = (u - in.cx) / in.fx, y = (v - in.cy) / in.fy;
      e.table[static_cast<size_t>(v) * in.width + u] =
          static_cast<float>(1 / std::sqrt(x * x + y * y + 1));
    }
  cache.push_back(std::move(e));
  return cache.back().table.data();
}

}  // namespace

DepthImage apply_sensor(const DepthRender& clean, const Intrinsics& in, const SensorModel& m,
                        const CommonShift& shift, uint64_t seed) {
  static const GrazingTable grazing;
  const int W = clean.width, H = clean.height;
  DepthImage out;
  out.width = W;
  out.height = H;
  out.mm.assign(static_cast<size_t>(W) * H, 0);
  FastRng rng(seed);
  const float cos_max = static_cast<float>(std::cos(m.max_incidence_deg * kHalfPi / 90.0));
  const float thr = static_cast<float>(m.edge_threshold_m);
  const bool edges = m.lateral_sigma_px > 0 || m.flying_pixel_prob > 0;
  const float inv_fx = static_cast<float>(1 / in.fx), inv_fy = static_cast<float>(1 / in.fy);
  const float rnorm_x = static_cast<float>(1 / std::max(in.cx, W - 1 - in.cx));
  const float rnorm_y = static_cast<float>(1 / std::max(in.cy, H - 1 - in.cy));
  const auto& z = clean.z;

  const float* inv_norm = ray_inv_norms(in);
  const uint32_t drop_threshold =
      static_cast<uint32_t>(std::clamp(m.dropout_prob, 0.0, 1.0) * 65536.0);
  const float range_lo = static_cast<float>(m.min_range_m),
              range_hi = static_cast<float>(m.max_range_m);
  const float zmin = range_lo - 0.05f, zmax = range_hi + 0.05f;
  const float noise_scale = m.axial_noise ? static_cast<float>(m.axial_noise_scale) : 0.0f;
  const float lateral = static_cast<float>(m.lateral_sigma_px);
  const float fly = static_cast<float>(m.flying_pixel_prob);
  const float offset = static_cast<float>(shift.offset_mm);
  const float radial = static_cast<float>(shift.radial_mm) * 0.5f;
  const Eigen::Vector3f* normals = clean.normals.data();
  const int32_t* faces = clean.face.data();
  // Ray x per column, ray y per row; squared radial coordinate for the common shift.
  std::vector<float> ray_x(W), ru2(W);
  for (int u = 0; u < W; ++u) {
    ray_x[u] = (u - static_cast<float>(in.cx)) * inv_fx;
    const float r = (u - static_cast<float>(in.cx)) * rnorm_x;
    ru2[u] = r * r;
  }

  // Depth edges first, in a branch-free pass: a neighbour with no return or a step in depth.
  thread_local std::vector<uint8_t> edge;
  edge.assign(z.size(), 0);
  if (edges) {
    for (int v = 0; v < H; ++v) {
      const float* row = &z[static_cast<size_t>(v) * W];
      const float* up = v > 0 ? row - W : row;
      const float* down = v + 1 < H ? row + W : row;
      uint8_t* e = &edge[static_cast<size_t>(v) * W];
      for (int u = 1; u + 1 < W; ++u) {
        const float c = row[u];
        // Bitwise, not logical, operators: no branches, so the loop vectorises.
        const int step = (std::abs(row[u - 1] - c) > thr) | (std::abs(row[u + 1] - c) > thr) |
                         (std::abs(up[u] - c) > thr) | (std::abs(down[u] - c) > thr);
        const int hole =
            (row[u - 1] == 0.0f) | (row[u + 1] == 0.0f) | (up[u] == 0.0f) | (down[u] == 0.0f);
        e[u] = static_cast<uint8_t>(step | hole);
      }
      e[0] = e[W - 1] = 1;
    }
  }
  const float* normal_table = FastRng::normal_table();
  const bool field = shift.tilt_x_mm != 0 || shift.tilt_y_mm != 0 || shift.wave_mm != 0;
  thread_local std::vector<float> field_row;
  field_row.assign(field ? W : 0, 0.0f);

  for (int v = 0; v < H; ++v) {
    const float ry = (v - static_cast<float>(in.cy)) * inv_fy;
    const float rv = (v - static_cast<float>(in.cy)) * rnorm_y;
    const float rv2 = rv * rv;
    if (field)
      for (int u = 0; u < W; ++u) {
        const double x = (u - in.cx) * rnorm_x, y = rv;
        field_row[u] = static_cast<float>(
            shift.tilt_x_mm * x + shift.tilt_y_mm * y +
            shift.wave_mm * std::sin(shift.wave_kx * x + shift.wave_ky * y + shift.wave_phase));
      }
    for (int u = 0; u < W; ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      const float zp = z[p];
      if (zp == 0.0f || zp < zmin || zp > zmax) continue;
      // One random word a pixel: bits 0–15 noise, 16–31 dropout.
      const uint64_t bits = rng.next();
      if (static_cast<uint32_t>((bits >> 16) & 0xFFFF) < drop_threshold) continue;
      size_t src = p;
      float depth = zp;
      if (edge[p]) {
        // The far side of the largest step, for a flying pixel.
        float far_z = 0, step = 0;
        const size_t nb[4] = {u > 0 ? p - 1 : p, u + 1 < W ? p + 1 : p, v > 0 ? p - W : p,
                              v + 1 < H ? p + W : p};
        for (size_t q : nb) {
          const float d = std::abs(z[q] - depth);
          if (z[q] != 0.0f && d > thr && d > step) {
            step = d;
            far_z = z[q];
          }
        }
        if (lateral > 0) {
          const int du = static_cast<int>(std::lround(lateral * rng.normal()));
          const int dv = static_cast<int>(std::lround(lateral * rng.normal()));
          const int su = std::clamp(u + std::clamp(du, -2, 2), 0, W - 1);
          const int sv = std::clamp(v + std::clamp(dv, -2, 2), 0, H - 1);
          src = static_cast<size_t>(sv) * W + su;
          depth = z[src];
          if (depth == 0.0f) continue;
        }
        if (far_z > 0 && rng.uniform() < fly) {
          const float a = static_cast<float>(0.2 + 0.6 * rng.uniform());
          depth = depth + a * (far_z - depth);
        }
      }
      if (depth < range_lo || depth > range_hi) continue;
      // Incidence angle between the pixel ray and the surface seen.
      const Eigen::Vector3f& n = normals[faces[src]];
      const float c = std::abs(n.x() * ray_x[u] + n.y() * ry + n.z()) * inv_norm[p];
      if (c < cos_max) continue;
      const float sigma = noise_scale * breathcam::kinect_axial_sigma_mm(depth, grazing(c));
      const float mm = depth * 1000.0f + offset + radial * (ru2[u] + rv2) +
                       (field ? field_row[u] : 0.0f) +
                       sigma * FastRng::normal_from_bits(normal_table, static_cast<uint16_t>(bits));
      // Round to the whole millimetres the format holds (mm > 0 here).
      out.mm[p] = static_cast<uint16_t>(std::min(mm + 0.5f, 65535.0f));
    }
  }
  return out;
}

}  // namespace breathcam::sim
