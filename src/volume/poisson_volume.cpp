#include "volume/poisson_volume.h"

#include <chrono>

#include "io/error.h"
#include "volume/camera_rays.h"
#include "volume/mesh_volume.h"

namespace breathcam {

PoissonVolume::PoissonVolume(const std::vector<CameraInfo>& cameras, const Rig& rig, const Roi& roi,
                             PoissonVolumeOptions options)
    : roi_(roi), o_(options) {
  if (cameras.empty()) throw Error("poisson: no cameras");
  if (!(roi.min.array() < roi.max.array()).all()) throw Error("poisson: the ROI is empty");
  params_ = detail::rig_cameras(cameras, rig);
  for (const CameraParameters& p : params_)
    mattress_px_.push_back(detail::mattress_pixels(detail::camera_rays(p), roi, o_.mattress));
}

namespace {
double seconds_since(std::chrono::steady_clock::time_point& t) {
  const auto now = std::chrono::steady_clock::now();
  const double s = std::chrono::duration<double>(now - t).count();
  t = now;
  return s;
}
}  // namespace

PoissonSample PoissonVolume::compute(const FrameSet& set) const {
  auto clock = std::chrono::steady_clock::now();
  PoissonSample r;
  r.sample.t_s = set.t_s;
  PointCloud merged;
  for (const auto& f : set.frames) {
    DepthCorrection corr;
    if (o_.mattress_reference) {
      const MattressFit m =
          detail::fit_mattress_reference(f->depth, mattress_px_.at(f->camera), o_.mattress);
      if (m.ok) corr = m.correction;
    }
    const PointCloud pts = depth_to_points(f->depth, params_.at(f->camera), roi_, corr, o_.points);
    merged.points.insert(merged.points.end(), pts.points.begin(), pts.points.end());
  }
  r.points_in = static_cast<int>(merged.size());
  const size_t needed = std::max<size_t>(100, o_.outliers.neighbours + 1);
  if (merged.size() < needed)
    throw Error("poisson: only " + std::to_string(merged.size()) +
                " points inside the ROI at t = " + std::to_string(set.t_s) + " s (need " +
                std::to_string(needed) + ")");
  r.seconds.points = seconds_since(clock);
  const PointCloud cleaned = remove_statistical_outliers(merged, o_.outliers);
  r.seconds.outliers = seconds_since(clock);
  r.cloud = estimate_oriented_normals(cleaned, o_.normals);
  r.seconds.normals = seconds_since(clock);
  r.mesh = poisson_reconstruction(r.cloud, o_.poisson).mesh;
  r.seconds.poisson = seconds_since(clock);
  r.sample.volume_ml = mesh_volume_above_plane_ml(r.mesh, roi_, o_.closing, &r.closed);
  r.seconds.closing = seconds_since(clock);
  return r;
}

}  // namespace breathcam
