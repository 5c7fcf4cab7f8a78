#pragma once
/// Plain data passed between pipeline stages. Units: metres, millimetres for
/// depth pixels, millilitres, seconds (see shared/spec/formats.md).
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace breathcam {

/// Pinhole intrinsics of one camera (Open3D PinholeCameraIntrinsic).
/// Pixel (u, v) integer coordinates are pixel centres: u = fx·x/z + cx.
struct Intrinsics {
  int width = 0;   ///< pixels
  int height = 0;  ///< pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;
  /// OpenCV's order and lengths: 4, 5, 8, 12 or 14 coefficients, k1, k2, p1,
  /// p2[, k3[, k4, k5, k6[, s1…s4[, τx, τy]]]] (8: the rational model of
  /// Azure Kinect and Orbbec Femto cameras); std::nullopt when there is none.
  std::optional<std::vector<double>> distortion;
};

/// uint16 depth image: millimetres along the optical axis, 0 = no measurement.
struct DepthImage {
  int width = 0, height = 0;
  std::vector<uint16_t> mm;  ///< row-major, width*height
  uint16_t at(int u, int v) const { return mm[static_cast<size_t>(v) * width + u]; }
};

/// Grey (IR) image, 8 or 16 bits per pixel, pixel-aligned with depth.
struct GreyImage {
  int width = 0, height = 0;
  int bits = 8;                  ///< 8 or 16
  std::vector<uint16_t> values;  ///< row-major, width*height
};

/// 8-bit RGB image, pixel-aligned with depth.
struct ColorImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  ///< row-major, 3 bytes per pixel
};

/// One capture of one camera.
struct Frame {
  int camera = 0;     ///< index into the source's camera list
  int64_t index = 0;  ///< frame number within this camera's stream
  double t_s = 0;     ///< capture time, session clock
  DepthImage depth;
  std::optional<GreyImage> ir;
  std::optional<ColorImage> color;
};

/// ChArUco calibration board (spec §2).
struct Board {
  std::string type = "charuco";
  int squares_x = 7, squares_y = 5;
  double square_length_m = 0.04;
  double marker_length_m = 0.03;
  std::string dictionary = "DICT_5X5_100";
};

/// Axis-aligned box in world metres.
struct Roi {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
};

/// Intrinsics and pose of one camera (Open3D PinholeCameraParameters).
struct CameraParameters {
  Intrinsics intrinsics;
  /// world→camera rigid transform; camera frame x right, y down, z forward.
  Eigen::Isometry3d world_to_camera = Eigen::Isometry3d::Identity();
};

/// Per-camera correction of depth shifts common to large parts of the image,
/// in mm: corrected = depth − shift, with x = (u − cx)/rx and y = (v − cy)/ry
/// (rx, ry: the principal point's largest distances to the image's edges, so
/// |x|, |y| ≤ 1 and r² = (x² + y²)/2 is 1 at the corners):
/// shift = offset_mm + radial_mm·r² + Σₖ field_mm[k]·mₖ(x, y), over the
/// monomials m = x, y, x², xy, x³, x²y, xy², y³ (a smooth field, issue 12;
/// all zero: offset and radial term only).
struct DepthCorrection {
  double offset_mm = 0;
  double radial_mm = 0;
  std::array<double, 8> field_mm{};
};

/// Calibrated rig (spec §4).
struct Rig {
  Board board;
  std::map<std::string, CameraParameters> cameras;
  std::map<std::string, double> residual_mm;
};

/// What the reference instrument reported (reference.json).
struct Reference {
  double vt_ml = 0, rr_bpm = 0, it_s = 0;
};

/// One term of a sample's time kernel: the curve's value at t_s + dt_s, with
/// this weight.
struct SampleTap {
  float dt_s = 0;
  float weight = 0;
};

/// One sample of a volume-time curve.
struct VolumeSample {
  VolumeSample() = default;
  VolumeSample(double t, double v, std::vector<SampleTap> kernel = {})
      : t_s(t), volume_ml(v), taps(std::move(kernel)) {}
  double t_s = 0;
  double volume_ml = 0;
  /// How the sample was formed in time, when not at t_s alone: cameras that
  /// are not synchronised are each interpolated between two of their frames
  /// to t_s, so the sample is Σ weight · V(t_s + dt_s) over these taps
  /// (weights sum to 1), which rounds a breath's corners at a low frame rate.
  /// The breath fit models the same mixture. Empty: the value at t_s.
  std::vector<SampleTap> taps;
};

}  // namespace breathcam
