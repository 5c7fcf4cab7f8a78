#include "volume/mattress_reference.h"

#include <cmath>

#include "io/pinhole.h"
#include "volume/camera_rays.h"

namespace breathcam {

MattressFit fit_mattress_reference(const DepthImage& depth, const CameraParameters& cam,
                                   const Roi& roi, const MattressReferenceOptions& o) {
  return detail::fit_mattress_reference(
      depth, detail::mattress_pixels(detail::camera_rays(cam), roi, o), o);
}

detail::MattressPixels detail::mattress_pixels(const CameraRays& rays, const Roi& roi,
                                               const MattressReferenceOptions& o) {
  MattressPixels m;
  m.centre_z = static_cast<float>(rays.centre.z());
  const double x0 = roi.min.x(), x1 = roi.max.x(), y0 = roi.min.y(), y1 = roi.max.y(),
               g = o.margin_m;
  for (size_t p = 0; p < rays.ray.size(); ++p) {
    const Eigen::Vector3d d = rays.ray[p].cast<double>();
    if (d.z() >= 0) continue;  // never reaches the mattress
    const Eigen::Vector3d w = rays.centre + d * (-rays.centre.z() / d.z());
    const bool in_ring = w.x() > x0 - g && w.x() < x1 + g && w.y() > y0 - g && w.y() < y1 + g;
    const bool in_roi = w.x() > x0 && w.x() < x1 && w.y() > y0 && w.y() < y1;
    if (!in_ring || in_roi) continue;
    m.index.push_back(static_cast<uint32_t>(p));
    m.g.push_back(static_cast<float>(d.z()));
    m.half_r2.push_back(rays.half_r2[p]);
  }
  return m;
}

MattressFit detail::fit_mattress_reference(const DepthImage& depth, const MattressPixels& px,
                                           const MattressReferenceOptions& o) {
  // World height of a mattress pixel: z = Cz + g·depth. A common shift
  // (offset + radial·r²/2, mm) adds g·shift/1000: least squares over the
  // pixels within the tolerance of z = 0, a little ridge on the radial term.
  const float tol = static_cast<float>(o.tolerance_m);
  double a00 = 0, a01 = 0, a11 = 0, b0 = 0, b1 = 0, zz = 0;
  int n = 0;
  for (size_t k = 0; k < px.index.size(); ++k) {
    const uint16_t mm = depth.mm[px.index[k]];
    if (!mm) continue;
    const float z = px.centre_z + px.g[k] * (mm * 0.001f);
    if (std::abs(z) > tol) continue;
    const double g = px.g[k] * 1e-3, gr = g * px.half_r2[k];
    a00 += g * g;
    a01 += g * gr;
    a11 += gr * gr;
    b0 += g * z;
    b1 += gr * z;
    zz += static_cast<double>(z) * z;
    ++n;
  }
  MattressFit fit;
  if (n < o.min_points) return fit;
  a11 += 1e-3 * a00;
  const double det = a00 * a11 - a01 * a01;
  if (!(det > 0)) return fit;
  const double off = (a11 * b0 - a01 * b1) / det, rad = (a00 * b1 - a01 * b0) / det;
  fit.correction = {off, rad};
  // Residual Σ(z − A·x)² = Σz² − 2·bᵀx + xᵀA x.
  const double res = zz - 2 * (b0 * off + b1 * rad) +
                     (a00 * off * off + 2 * a01 * off * rad + (a11 - 1e-3 * a00) * rad * rad);
  fit.rms_mm = std::sqrt(std::max(0.0, res) / n) * 1000;
  fit.points = n;
  fit.ok = true;
  return fit;
}

}  // namespace breathcam
