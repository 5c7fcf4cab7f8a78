#pragma once
/// Simulated depth cameras: intrinsics, pose, timing and sensor model.
#include <Eigen/Geometry>

#include <string>
#include <vector>

#include "io/types.h"

namespace breathcam::sim {

/// Time-of-flight sensor model. Defaults: Kinect v2 (see docs/simulator.md
/// for sources). Every effect can be switched off for tests.
struct SensorModel {
  bool axial_noise = true;         ///< Fankhauser et al. 2015 axial σ(z, θ)
  double axial_noise_scale = 1.0;  ///< multiplies σ (other sensors)
  double min_range_m = 0.5;        ///< no measurement nearer
  double max_range_m = 4.5;        ///< no measurement farther
  double max_incidence_deg = 80;   ///< no measurement at grazing incidence
  double lateral_sigma_px = 0.8;   ///< jitter of depth edges across the image
  double flying_pixel_prob = 0.3;  ///< share of depth-edge pixels mixed from both sides
  double edge_threshold_m = 0.02;  ///< depth step that makes an edge
  double dropout_prob = 0.002;     ///< random pixels with no measurement
  // Common-mode depth shifts of time-of-flight sensors (temperature, modulation):
  double frame_offset_sigma_mm = 0.3;  ///< frame-to-frame shift of the whole image
  double drift_sigma_mm = 1.0;         ///< slow thermal drift, Ornstein–Uhlenbeck σ
  double drift_tau_s = 30;             ///< its correlation time
  double drift_rate_mm_per_min = 0.5;  ///< warm-up trend
  double radial_drift_sigma_mm = 0.5;  ///< slow shift that grows towards the image corners
  /// A smooth error across the image drawn afresh every frame (issue 12):
  /// a tilt in x and in y and one slow plane wave (wavelength 1.5–4 image
  /// half-widths, random direction and phase), each of this σ in mm at the
  /// image's edges. 0 (the default): none. Real sensors show a fraction of a
  /// mm (docs/simulator.md).
  double frame_field_sigma_mm = 0;

  /// Everything off: exact depth, rounded to the 1 mm the format holds.
  static SensorModel ideal();
};

struct SimCamera {
  std::string name;
  Intrinsics intrinsics;
  Eigen::Isometry3d world_to_camera = Eigen::Isometry3d::Identity();
  double fps = 30;
  double phase_s = 0;        ///< time of frame 0 (cameras are not synchronised)
  double jitter_s = 0.001;   ///< σ of the capture instant around its nominal time
  double drop_prob = 0.003;  ///< chance that a frame is lost
  SensorModel sensor;
};

enum class SensorKind { KinectV2, AzureKinectNfov };

/// Placement of a rig around a target point on the bed.
struct RigSpec {
  int cameras = 2;
  double distance_m = 1.0;    ///< camera centre to target
  double elevation_deg = 45;  ///< above the mattress plane
  double azimuth0_deg = -45;  ///< first camera's direction from the target; others evenly spaced
  SensorKind sensor = SensorKind::KinectV2;
  std::vector<double> fps;                    ///< per camera; empty = 30 for all
  std::vector<double> elevations_deg;         ///< per camera; empty = elevation_deg for all
  std::vector<double> distances_m;            ///< per camera; empty = distance_m for all
  Eigen::Vector3d target{0.14, -0.10, 0.04};  ///< world point the cameras look at
};

/// Camera looking from `eye` at `target` with image "up" towards world +z.
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

/// A rig of the given spec; unit-to-unit spread of intrinsics and timing drawn from seed.
std::vector<SimCamera> make_rig(const RigSpec& spec, uint64_t seed);

/// Intrinsics of a nominal sensor (no unit spread).
Intrinsics nominal_intrinsics(SensorKind kind);

/// Unit ray direction (camera frame) through pixel (u, v) of a pinhole camera.
Eigen::Vector3d pixel_ray(const Intrinsics& in, double u, double v);

}  // namespace breathcam::sim
