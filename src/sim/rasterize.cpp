#include "sim/rasterize.h"

#include <algorithm>
#include <cmath>

namespace breathcam::sim {

void DepthRender::finish() {
  for (float& v : z)
    if (v > 0) v = 1.0f / v;
}

void DepthRender::reset(int w, int h) {
  width = w;
  height = h;
  z.assign(static_cast<size_t>(w) * h, 0.0f);
  face.assign(static_cast<size_t>(w) * h, -1);
  normals.clear();
  materials.clear();
}

namespace {

constexpr double kNear = 0.05;  // metres

struct Projected {
  double u, v, iz;  // pixel coordinates and 1/z
};

Projected project(const Eigen::Vector3d& p, const Intrinsics& in) {
  const double iz = 1.0 / p.z();
  return {in.fx * p.x() * iz + in.cx, in.fy * p.y() * iz + in.cy, iz};
}

// 1/z is affine in pixel coordinates over a planar triangle, so
// interpolating it barycentrically gives exact depth for planes.
void draw_triangle(Projected a, Projected b, Projected c, int32_t face_id, DepthRender& out) {
  double area = (b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u);
  if (std::abs(area) < 1e-14) return;
  if (area < 0) {
    std::swap(b, c);
    area = -area;
  }
  const int u0 = std::max(0, static_cast<int>(std::ceil(std::min({a.u, b.u, c.u}))));
  const int u1 = std::min(out.width - 1, static_cast<int>(std::floor(std::max({a.u, b.u, c.u}))));
  const int v0 = std::max(0, static_cast<int>(std::ceil(std::min({a.v, b.v, c.v}))));
  const int v1 = std::min(out.height - 1, static_cast<int>(std::floor(std::max({a.v, b.v, c.v}))));
  if (u0 > u1 || v0 > v1) return;
  // Edge function E_ab(P) = (b - a) × (P - a), affine: A·u + B·v + C.
  auto coeffs = [](const Projected& p, const Projected& q, double& A, double& B, double& C) {
    A = -(q.v - p.v);
    B = q.u - p.u;
    C = -(A * p.u + B * p.v);
  };
  double A0, B0, C0, A1, B1, C1, A2, B2, C2;
  coeffs(b, c, A0, B0, C0);  // weight of a
  coeffs(c, a, A1, B1, C1);  // weight of b
  coeffs(a, b, A2, B2, C2);  // weight of c
  const double inv_area = 1.0 / area;
  // Normalised barycentrics weight 1/z: iz(u, v) = Iu·u + Iv·v + I0.
  const double Iu = (A0 * a.iz + A1 * b.iz + A2 * c.iz) * inv_area;
  const double Iv = (B0 * a.iz + B1 * b.iz + B2 * c.iz) * inv_area;
  const double I0 = (C0 * a.iz + C1 * b.iz + C2 * c.iz) * inv_area;
  const double eps = -1e-9 * area;  // inclusive edges: no cracks between neighbours
  const double A[3] = {A0, A1, A2}, B[3] = {B0, B1, B2}, Cc[3] = {C0, C1, C2};
  const double invA[3] = {A0 != 0 ? 1 / A0 : 0, A1 != 0 ? 1 / A1 : 0, A2 != 0 ? 1 / A2 : 0};
  for (int v = v0; v <= v1; ++v) {
    // The covered span of this row, from the three half-planes A·u + B·v + C ≥ eps;
    // one pixel of slack each side, the exact test below decides.
    double lo = u0, hi = u1;
    for (int k = 0; k < 3; ++k) {
      const double rest = B[k] * v + Cc[k] - eps;
      if (A[k] > 0) {
        lo = std::max(lo, std::ceil(-rest * invA[k]) - 1);
      } else if (A[k] < 0) {
        hi = std::min(hi, std::floor(-rest * invA[k]) + 1);
      } else if (rest < 0) {
        hi = lo - 1;
      }
    }
    if (lo > hi) continue;
    const int ua = static_cast<int>(lo), ub = static_cast<int>(hi);
    double e0 = A0 * ua + B0 * v + C0, e1 = A1 * ua + B1 * v + C1, e2 = A2 * ua + B2 * v + C2;
    float* zrow = &out.z[static_cast<size_t>(v) * out.width];
    int32_t* frow = &out.face[static_cast<size_t>(v) * out.width];
    for (int u = ua; u <= ub; ++u, e0 += A0, e1 += A1, e2 += A2) {
      if (e0 < eps || e1 < eps || e2 < eps) continue;
      // The buffer holds 1/z while drawing: larger is nearer, no division per sample.
      const float iz = static_cast<float>(Iu * u + Iv * v + I0);
      if (iz > zrow[u]) {
        zrow[u] = iz;
        frow[u] = face_id;
      }
    }
  }
}

}  // namespace

void rasterize(const std::vector<Eigen::Vector3d>& V, const std::vector<Eigen::Vector3i>& F,
               uint8_t material, const Eigen::Isometry3d& T, const Intrinsics& in,
               DepthRender& out) {
  thread_local std::vector<Eigen::Vector3d> Vc;
  Vc.resize(V.size());
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d t = T.translation();
  for (size_t i = 0; i < V.size(); ++i) Vc[i] = R * V[i] + t;

  for (const auto& f : F) {
    const Eigen::Vector3d& a = Vc[f[0]];
    const Eigen::Vector3d& b = Vc[f[1]];
    const Eigen::Vector3d& c = Vc[f[2]];
    if (a.z() < kNear && b.z() < kNear && c.z() < kNear) continue;
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.dot(a) >= 0) continue;  // seen from behind or edge-on
    const int32_t id = static_cast<int32_t>(out.normals.size());
    out.normals.push_back(n.normalized().cast<float>());
    out.materials.push_back(material);
    if (a.z() >= kNear && b.z() >= kNear && c.z() >= kNear) {
      draw_triangle(project(a, in), project(b, in), project(c, in), id, out);
      continue;
    }
    // Clip against the near plane (Sutherland–Hodgman), then fan.
    const Eigen::Vector3d* tri[3] = {&a, &b, &c};
    Eigen::Vector3d poly[4];
    int n_poly = 0;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = *tri[k];
      const Eigen::Vector3d& q = *tri[(k + 1) % 3];
      const bool pin = p.z() >= kNear, qin = q.z() >= kNear;
      if (pin) poly[n_poly++] = p;
      if (pin != qin) poly[n_poly++] = p + (q - p) * ((kNear - p.z()) / (q.z() - p.z()));
    }
    for (int k = 1; k + 1 < n_poly; ++k)
      draw_triangle(project(poly[0], in), project(poly[k], in), project(poly[k + 1], in), id, out);
  }
}

}  // namespace breathcam::sim
