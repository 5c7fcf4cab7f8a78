#pragma once
/// A RealSense D435-like chest-depth curve: one stereo depth camera looking at
/// the adult torso phantom's chest, the mean depth of a fixed image box over the
/// upper chest every frame, with the stereo camera's spatially correlated noise
/// (docs/simulator.md, "Chest-depth curve"). The curve is the box's mean HEIGHT
/// towards the camera, −(mean depth) in mm, so that inspiration goes up (raw
/// depth curves need `breathcam analyse --invert`).
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

#include "io/types.h"
#include "sim/breathing.h"
#include "sim/camera.h"
#include "sim/scene.h"

namespace breathcam::sim {

/// Nominal D435 depth stream at 848 × 480: about 87° × 58°, fx = fy = 420 px,
/// principal point at the centre, no distortion.
Intrinsics d435_intrinsics();

struct ChestDepthOptions {
  // --- camera
  double distance_m = 2.0;  ///< camera centre to the chest box's centre on the rest surface
  /// Direction from the chest to the camera above the mattress plane; 90: straight
  /// down, so that the chest moves along the optical axis (as for a person facing it).
  double elevation_deg = 90;
  double azimuth_deg = 0;  ///< about world z, from +x (the head); used when elevation < 90
  Intrinsics intrinsics = d435_intrinsics();
  double fps = 15;
  double duration_s = 65;
  uint64_t seed = 1;

  // --- breathing (BreathingCurve::spontaneous: paced, so with little variation)
  double rr_bpm = 12;
  double rr_cv = 0.03;
  double vt_ml = 500;
  double vt_cv = 0.05;
  double it_fraction = 0.4;  ///< mean inspiratory time ÷ mean period
  double it_cv = 0.03;
  double tau_fraction = 1.0 / 6;  ///< expiratory time constant ÷ mean period
  double abdomen_fraction = 0.5;  ///< share of each breath's volume in the abdomen

  // --- the chest box: a world rectangle on the torso, centred across the body
  /// Centre along the body: the phantom's chest bump (chest_center × half_length
  /// from the torso centre towards the head) plus this offset, metres.
  double box_offset_m = 0;
  double box_along_m = 0.16;   ///< extent along the body (world x)
  double box_across_m = 0.20;  ///< extent across the body (world y)

  // --- stereo depth noise, all in the disparity domain (depth error ∝ z²)
  bool noise = true;  ///< false: the exact depth, unrounded (the curve is then the clean one)
  double baseline_mm = 50;
  /// RMS disparity error of one pixel: σz = z²·subpixel_px / (fx·baseline).
  /// 0.03 px gives 1.4 / 5.7 / 12.9 mm at 1 / 2 / 3 m with fx = 420 (Intel quotes
  /// 0.08 px as typical, which gives 2.7 times as much: docs/simulator.md).
  double subpixel_px = 0.03;
  /// Distance at which the per-pixel noise's correlation falls to 1/e: white
  /// noise blurred by a Gaussian of σ = corr_length_px / 2, rescaled to unit σ
  /// (stereo matching windows; correlation exp(−r² / corr_length²)). Longer
  /// correlations keep most of the pixel σ in the box mean and make it grow as
  /// z³–z⁴ (the box has fewer pixels farther away): at 20 px the curve's σ is
  /// 3.9 / 10.2 mm at 2 / 3 m without the frame-wide error, SNR 0.50 / 0.19
  /// (docs/simulator.md).
  double corr_length_px = 2;
  /// Frame-wide disparity error, given as its depth σ at 1 m (mm; ∝ z² elsewhere):
  /// a common offset of that σ, and a tilt whose σ at the image's edges is that too.
  /// 0.28 makes the curve's per-sample SNR ≈ 1.5 at 2 m and ≈ 0.6 at 3 m.
  double common_noise_mm = 0.28;
  /// Slow posture drift of the chest along the optical axis: Ornstein–Uhlenbeck,
  /// σ in mm (not ∝ z²: the body moves) and correlation time in s. 0: none.
  double drift_sd_mm = 1.5;
  double drift_tau_s = 15;
  double invalid_fraction = 0.02;  ///< pixels with no depth at random (left out of the mean)
  bool quantise = true;            ///< depth in whole millimetres, as the D435's default unit
};

/// The chest box in image pixels: columns u0…u1 and rows v0…v1, inclusive.
struct ChestBox {
  int u0 = 0, u1 = -1, v0 = 0, v1 = -1;
  int width() const { return u1 - u0 + 1; }
  int height() const { return v1 - v0 + 1; }
  int pixels() const { return width() * height(); }
};

struct ChestDepthCurve {
  /// t_s and the box's mean height towards the camera, mm (−mean depth); in
  /// VolumeSample's volume_ml field, for write_volume_csv and analyse_breaths.
  std::vector<VolumeSample> curve;
  /// The same instants from the exact depth: no noise, drift, rounding or dropouts.
  std::vector<VolumeSample> clean;
  /// Every breath of the BreathingCurve used, including those that start before
  /// 0 or end after the curve.
  std::vector<Breath> breaths;
  /// SD over the samples of curve − clean − drift: the per-sample noise.
  double noise_sd_mm = 0;
  /// SD of curve − clean, the posture drift included.
  double error_sd_mm = 0;
  /// Mean over the breaths inside the curve (start ≥ first sample, peak ≤ last)
  /// of the clean height at the breath's peak minus at its start, rendered at
  /// those exact instants.
  double amplitude_mm = 0;
  double snr() const { return noise_sd_mm > 0 ? amplitude_mm / noise_sd_mm : 0; }
  /// The true rate as eq. 4 counts it: 60 (n − 1) / (last peak − first peak)
  /// over the breaths inside the curve (start ≥ first sample, end ≤ last), /min;
  /// 0 with fewer than two.
  double true_rate_bpm() const;
  /// Per-pixel noise σ at the box centre's depth (before averaging), mm.
  double pixel_noise_mm = 0;
  ChestBox box;
  SimCamera camera;  ///< full-frame intrinsics and pose
};

/// Everything of one chest-depth recording; frames render on demand.
class ChestDepthSimulator {
 public:
  explicit ChestDepthSimulator(const ChestDepthOptions& options);

  const ChestDepthOptions& options() const { return o_; }
  const Scene& scene() const { return scene_; }
  const SimCamera& camera() const { return camera_; }
  const BreathingCurve& breathing() const { return breathing_; }
  const ChestBox& box() const { return box_; }
  /// The box's centre on the torso's rest surface (world, metres), the camera's target.
  const Eigen::Vector3d& target() const { return target_; }
  int frame_count() const { return static_cast<int>(times_.size()); }
  double frame_time(int index) const { return times_.at(index); }

  /// Torso vertices at time t (volume from the breathing curve, solved exactly).
  void torso_vertices(double t_s, std::vector<Eigen::Vector3d>& out) const;

  /// One frame over the box, row-major (box().width() per row), depth in mm
  /// along the optical axis: `clean_mm` exact, `depth_mm` as measured (0 = no
  /// depth). `drift_mm` is the posture drift of that frame (height, mm).
  struct BoxFrame {
    double t_s = 0;
    std::vector<float> clean_mm, depth_mm;
    double drift_mm = 0;
  };
  void render_frame(int index, BoxFrame& out) const;
  /// The clean box-mean height (−mean depth, mm) at any instant.
  double clean_height_mm(double t_s) const;

  ChestDepthCurve run() const;

 private:
  void render_clean_box(double t_s, std::vector<float>& clean_mm) const;

  ChestDepthOptions o_;
  Scene scene_;
  BreathingCurve breathing_;
  SimCamera camera_, crop_;  // crop_: the box only (shifted principal point)
  ChestBox box_;
  Eigen::Vector3d target_;
  std::vector<double> times_, drift_mm_;
  std::vector<float> kernel_;  // normalised 1-D Gaussian of the noise's blur
  float kernel_gain_ = 1;      // restores unit σ after the blur
};

/// ChestDepthSimulator(options).run().
ChestDepthCurve chest_depth_curve(const ChestDepthOptions& options = {});

}  // namespace breathcam::sim
