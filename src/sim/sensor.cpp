#include "sim/sensor.h"

#include <algorithm>
#include <array>
#include <cmath>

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
      t_[i] = static_cast<float>(th * th / ((kHalfPi - th) * (kHalfPi - th)));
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
}  // namespace

double kinect_axial_sigma_mm(double z, double th) {
  return 1.5 - 0.5 * z + 0.3 * z * z +
         0.1 * std::pow(z, 1.5) * th * th / ((kHalfPi - th) * (kHalfPi - th));
}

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

  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      if (z[p] == 0.0f) continue;
      size_t src = p;
      float depth = z[p];
      if (edges) {
        // A depth edge: a neighbour with no return or a step in depth.
        float far_z = 0, step = 0;
        const int nu[4] = {u - 1, u + 1, u, u};
        const int nv[4] = {v, v, v - 1, v + 1};
        bool edge = false;
        for (int k = 0; k < 4; ++k) {
          if (nu[k] < 0 || nu[k] >= W || nv[k] < 0 || nv[k] >= H) continue;
          const float q = z[static_cast<size_t>(nv[k]) * W + nu[k]];
          if (q == 0.0f) {
            edge = true;
          } else if (std::abs(q - depth) > thr) {
            edge = true;
            if (std::abs(q - depth) > step) {
              step = std::abs(q - depth);
              far_z = q;
            }
          }
        }
        if (edge) {
          if (m.lateral_sigma_px > 0) {
            const int du = static_cast<int>(std::lround(m.lateral_sigma_px * rng.normal()));
            const int dv = static_cast<int>(std::lround(m.lateral_sigma_px * rng.normal()));
            const int su = std::clamp(u + std::clamp(du, -2, 2), 0, W - 1);
            const int sv = std::clamp(v + std::clamp(dv, -2, 2), 0, H - 1);
            src = static_cast<size_t>(sv) * W + su;
            depth = z[src];
            if (depth == 0.0f) continue;
          }
          if (far_z > 0 && rng.uniform() < m.flying_pixel_prob) {
            const float a = static_cast<float>(0.2 + 0.6 * rng.uniform());
            depth = depth + a * (far_z - depth);
          }
        }
      }
      if (depth < m.min_range_m || depth > m.max_range_m) continue;
      // Incidence angle between the pixel ray and the surface seen.
      const float rx = (u - static_cast<float>(in.cx)) * inv_fx;
      const float ry = (v - static_cast<float>(in.cy)) * inv_fy;
      const Eigen::Vector3f& n = clean.normals[clean.face[src]];
      const float c =
          std::abs(n.x() * rx + n.y() * ry + n.z()) / std::sqrt(rx * rx + ry * ry + 1.0f);
      if (c < cos_max) continue;
      if (m.dropout_prob > 0 && rng.uniform() < m.dropout_prob) continue;
      double mm = depth * 1000.0 + shift.offset_mm;
      if (shift.radial_mm != 0) {
        const float ru = (u - static_cast<float>(in.cx)) * rnorm_x,
                    rv = (v - static_cast<float>(in.cy)) * rnorm_y;
        mm += shift.radial_mm * 0.5 * (ru * ru + rv * rv);
      }
      if (m.axial_noise) {
        const double sigma = m.axial_noise_scale * (1.5 - 0.5 * depth + 0.3 * depth * depth +
                                                    0.1 * depth * std::sqrt(depth) * grazing(c));
        mm += sigma * rng.normal();
      }
      mm = std::round(mm);  // the format holds whole millimetres
      out.mm[p] = static_cast<uint16_t>(std::clamp(mm, 0.0, 65535.0));
    }
  }
  return out;
}

}  // namespace breathcam::sim
