#include "volume/mattress_reference.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

#include "io/pinhole.h"
#include "volume/camera_rays.h"

namespace breathcam {

namespace {
// The shift's basis: 1, r², then DepthCorrection's monomials x, y, x², xy,
// x³, x²y, xy², y³. Orders 0…3 use the first 2, 4, 6 and 10.
constexpr int kTerms = 10;
constexpr std::array<int, 4> kOrderTerms = {2, 4, 6, 10};
using Basis = Eigen::Matrix<double, kTerms, 1>;

Basis basis(double half_r2, double x, double y) {
  Basis b;
  b << 1, half_r2, x, y, x * x, x * y, x * x * x, x * x * y, x * y * y, y * y * y;
  return b;
}

// A ring pixel's row of the design: the height a unit of each term puts there.
template <int M>
Eigen::Matrix<double, M, 1> design_row(const detail::MattressPixels& px, size_t k) {
  return (px.g[k] * 1e-3) * basis(px.half_r2[k], px.x[k], px.y[k]).template head<M>();
}

// The normal equations of the first M terms over the ring's pixels within
// the tolerance of z = 0: A (lower triangle), b, Σz², n. A is the whole
// ring's (fixed, px.gram) less the pixels left out this frame, which are few:
// a frame costs M multiply-adds a pixel, not M².
template <int M>
void accumulate(const DepthImage& depth, const detail::MattressPixels& px, float tol,
                Eigen::Matrix<double, kTerms, kTerms>& A, Basis& b, double& zz, int& n) {
  Eigen::Matrix<double, M, M> out = Eigen::Matrix<double, M, M>::Zero();
  Eigen::Matrix<double, M, 1> bm = Eigen::Matrix<double, M, 1>::Zero();
  for (size_t k = 0; k < px.index.size(); ++k) {
    const uint16_t mm = depth.mm[px.index[k]];
    const float z = px.centre_z + px.g[k] * (mm * 0.001f);
    const Eigen::Matrix<double, M, 1> a = design_row<M>(px, k);
    if (!mm || std::abs(z) > tol) {
      out.template selfadjointView<Eigen::Lower>().rankUpdate(a);
      continue;
    }
    bm += a * z;
    zz += static_cast<double>(z) * z;
    ++n;
  }
  const Eigen::Map<const Eigen::Matrix<double, kTerms, kTerms>> gram(px.gram.data());
  A.template topLeftCorner<M, M>() = gram.template topLeftCorner<M, M>() - out;
  b.template head<M>() = bm;
}
}  // namespace

MattressFit fit_mattress_reference(const DepthImage& depth, const CameraParameters& cam,
                                   const Roi& roi, const MattressReferenceOptions& o) {
  return detail::fit_mattress_reference(
      depth, detail::mattress_pixels(detail::camera_rays(cam), roi, o), o);
}

int FieldOrderChooser::add(const MattressFit& f) {
  for (int s = 0; s < 4; ++s) {
    const double d = f.roi_shift_mm[s] - f.roi_shift_mm[3];
    d2_[s] += d * d;
    var_[s] += f.roi_shift_var_mm2[s];
  }
  int best = 3;
  double best_mse = var_[3];
  for (int s = 2; s >= 0; --s) {
    const double mse = std::max(0.0, d2_[s] - (var_[3] - var_[s])) + var_[s];
    if (mse <= best_mse) {
      best = s;
      best_mse = mse;
    }
  }
  return best;
}

detail::MattressPixels detail::mattress_pixels(const CameraRays& rays, const Roi& roi,
                                               const MattressReferenceOptions& o) {
  MattressPixels m;
  m.centre_z = static_cast<float>(rays.centre.z());
  const double x0 = roi.min.x(), x1 = roi.max.x(), y0 = roi.min.y(), y1 = roi.max.y(),
               g = o.margin_m;
  Basis focus = Basis::Zero();
  double area = 0;
  for (size_t p = 0; p < rays.ray.size(); ++p) {
    const Eigen::Vector3d d = rays.ray[p].cast<double>();
    if (d.z() >= 0) continue;  // never reaches the mattress
    const Eigen::Vector3d w = rays.centre + d * (-rays.centre.z() / d.z());
    const bool in_ring = w.x() > x0 - g && w.x() < x1 + g && w.y() > y0 - g && w.y() < y1 + g;
    const bool in_roi = w.x() > x0 && w.x() < x1 && w.y() > y0 && w.y() < y1;
    const float xu = rays.x_col[p % rays.width], yv = rays.y_row[p / rays.width];
    if (in_roi) {
      // A pixel's footprint on z = 0 grows as depth² / |g|, depth = −Cz / g; a
      // depth shift s moves the height there by g·s.
      const double a = 1 / std::pow(std::abs(d.z()), 3);
      focus += a * d.z() * basis(rays.half_r2[p], xu, yv);
      area += a;
    }
    if (!in_ring || in_roi) continue;
    m.index.push_back(static_cast<uint32_t>(p));
    m.g.push_back(static_cast<float>(d.z()));
    m.half_r2.push_back(rays.half_r2[p]);
    m.x.push_back(xu);
    m.y.push_back(yv);
  }
  Eigen::Matrix<double, kTerms, kTerms> gram = Eigen::Matrix<double, kTerms, kTerms>::Zero();
  for (size_t k = 0; k < m.index.size(); ++k)
    gram.selfadjointView<Eigen::Lower>().rankUpdate(design_row<kTerms>(m, k));
  std::copy(gram.data(), gram.data() + kTerms * kTerms, m.gram.begin());
  if (area > 0)
    for (int k = 0; k < kTerms; ++k) m.focus[k] = focus[k] / area;
  return m;
}

MattressFit detail::fit_mattress_reference(const DepthImage& depth, const MattressPixels& px,
                                           const MattressReferenceOptions& o) {
  // World height of a mattress pixel: z = Cz + g·depth. A common shift
  // (Σ βₖ φₖ, mm) adds g·shift/1000: least squares over the pixels within the
  // tolerance of z = 0, a little ridge on the radial term (nearly collinear
  // with the offset over a ring).
  // Only the orders needed: a given one, or all four for the choice.
  const int top = o.field_order >= 0 ? std::min(o.field_order, 3) : 3;
  const float tol = static_cast<float>(o.tolerance_m);
  Eigen::Matrix<double, kTerms, kTerms> A = Eigen::Matrix<double, kTerms, kTerms>::Zero();
  Basis b = Basis::Zero();
  double zz = 0;
  int n = 0;
  switch (top) {
    case 0:
      accumulate<2>(depth, px, tol, A, b, zz, n);
      break;
    case 1:
      accumulate<4>(depth, px, tol, A, b, zz, n);
      break;
    case 2:
      accumulate<6>(depth, px, tol, A, b, zz, n);
      break;
    default:
      accumulate<10>(depth, px, tol, A, b, zz, n);
      break;
  }
  MattressFit fit;
  if (n < o.min_points) return fit;
  A = A.selfadjointView<Eigen::Lower>();
  A(1, 1) += 1e-3 * A(0, 0);
  for (int k = 2; k < kTerms; ++k) A(k, k) *= 1 + 1e-9;
  // Each order's solve, and cᵀA⁻¹c for its ROI estimate's variance, from one
  // factorisation. Residual Σ(z − aᵀβ)² = Σz² − 2·bᵀβ + βᵀAβ (the ridge left
  // in: it is tiny).
  const Eigen::Map<const Basis> c(px.focus.data());
  std::array<Basis, 4> beta;
  std::array<double, 4> leverage{};  // cᵀA⁻¹c, per unit of noise variance
  for (int s = 0; s <= top; ++s) {
    const int m = kOrderTerms[s];
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(A.topLeftCorner(m, m));
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 0).all()) {
      if (s == 0) return fit;
      beta[s] = beta[s - 1];  // a ring too small for this order: the order below
      leverage[s] = leverage[s - 1];
      continue;
    }
    beta[s] = Basis::Zero();
    beta[s].head(m) = ldlt.solve(b.head(m));
    leverage[s] = c.head(m).dot(ldlt.solve(c.head(m)));
  }
  for (int s = top + 1; s < 4; ++s) {  // not fitted: the highest that was
    beta[s] = beta[top];
    leverage[s] = leverage[top];
  }
  const double rss_full = std::max(0.0, zz - 2 * b.dot(beta[top]) + beta[top].dot(A * beta[top]));
  const double noise_var = rss_full / std::max(1, n - kOrderTerms[top]);  // m², per pixel
  for (int s = 0; s < 4; ++s) {
    DepthCorrection& d = fit.by_order[s];
    d.offset_mm = beta[s][0];
    d.radial_mm = beta[s][1];
    for (int k = 2; k < kTerms; ++k) d.field_mm[k - 2] = beta[s][k];
    fit.roi_shift_mm[s] = c.dot(beta[s]);
    fit.roi_shift_var_mm2[s] = noise_var * leverage[s];
  }
  // Order 0 reproduces the offset + radial fit exactly as before (its normal
  // equations are the same 2 × 2).
  fit.order = top;
  if (o.field_order < 0) {
    FieldOrderChooser one;
    fit.order = one.add(fit);
  }
  fit.correction = fit.by_order[fit.order];
  fit.rms_mm = std::sqrt(rss_full / n) * 1000;
  fit.points = n;
  fit.ok = true;
  return fit;
}

}  // namespace breathcam
