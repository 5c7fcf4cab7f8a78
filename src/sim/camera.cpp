#include "sim/camera.h"

#include <cmath>
#include <random>

#include "io/error.h"

namespace breathcam::sim {

SensorModel SensorModel::ideal() {
  SensorModel m;
  m.axial_noise = false;
  m.lateral_sigma_px = 0;
  m.flying_pixel_prob = 0;
  m.dropout_prob = 0;
  m.frame_offset_sigma_mm = 0;
  m.drift_sigma_mm = 0;
  m.drift_rate_mm_per_min = 0;
  m.radial_drift_sigma_mm = 0;
  return m;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();  // looking straight down
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R_cw;  // camera→world
  R_cw.col(0) = x;
  R_cw.col(1) = y;
  R_cw.col(2) = z;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_cw.transpose();
  T.translation() = -R_cw.transpose() * eye;
  return T;
}

Intrinsics nominal_intrinsics(SensorKind kind) {
  Intrinsics in;
  if (kind == SensorKind::KinectV2) {
    in.width = 512;
    in.height = 424;
    in.fx = in.fy = 365.0;
    in.cx = 256.0;
    in.cy = 212.0;
  } else {
    in.width = 640;
    in.height = 576;
    in.fx = in.fy = 504.0;
    in.cx = 320.0;
    in.cy = 288.0;
  }
  return in;
}

std::vector<SimCamera> make_rig(const RigSpec& spec, uint64_t seed) {
  if (spec.cameras < 1) throw Error("rig: need at least one camera");
  if (!spec.fps.empty() && static_cast<int>(spec.fps.size()) != spec.cameras)
    throw Error("rig: give one frame rate per camera");
  if (!spec.elevations_deg.empty() && static_cast<int>(spec.elevations_deg.size()) != spec.cameras)
    throw Error("rig: give one elevation per camera");
  if (!spec.distances_m.empty() && static_cast<int>(spec.distances_m.size()) != spec.cameras)
    throw Error("rig: give one distance per camera");
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 17);
  std::normal_distribution<double> n01(0, 1);
  std::uniform_real_distribution<double> u01(0, 1);
  const double pi = 3.14159265358979323846;
  std::vector<SimCamera> rig;
  for (int k = 0; k < spec.cameras; ++k) {
    SimCamera c;
    c.name = "cam" + std::to_string(k);
    c.intrinsics = nominal_intrinsics(spec.sensor);
    // Real units differ by a few pixels in focal length and principal point.
    c.intrinsics.fx += 1.5 * n01(rng);
    c.intrinsics.fy = c.intrinsics.fx * (1 + 0.002 * n01(rng));
    c.intrinsics.cx += 2.5 * n01(rng);
    c.intrinsics.cy += 3.0 * n01(rng);
    const double az = (spec.azimuth0_deg + 360.0 * k / spec.cameras) * pi / 180;
    const double el =
        (spec.elevations_deg.empty() ? spec.elevation_deg : spec.elevations_deg[k]) * pi / 180;
    const double dist = spec.distances_m.empty() ? spec.distance_m : spec.distances_m[k];
    const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              std::sin(el));
    c.world_to_camera = look_at(spec.target + dist * dir, spec.target);
    c.fps = spec.fps.empty() ? 30.0 : spec.fps[k];
    c.phase_s = u01(rng) / c.fps;
    if (spec.sensor == SensorKind::AzureKinectNfov) {
      c.sensor.max_range_m = 3.86;
      c.sensor.axial_noise_scale = 0.8;
      c.sensor.lateral_sigma_px = 0.6;
    }
    rig.push_back(c);
  }
  return rig;
}

Eigen::Vector3d pixel_ray(const Intrinsics& in, double u, double v) {
  return Eigen::Vector3d((u - in.cx) / in.fx, (v - in.cy) / in.fy, 1.0).normalized();
}

}  // namespace breathcam::sim
