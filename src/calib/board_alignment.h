#pragma once
/// Board pose from the whole printed pattern: the image model of the board
/// (its squares and markers, drawn as printed) fitted to the IR image by least
/// squares over every pixel of the board, not over a few corner points.
///
/// Why: a ChArUco corner at low resolution has only the few pixels between it
/// and the nearest marker to be located by (±1.5–3 px at 1.5 m on a Kinect
/// v2), so each corner carries a systematic error of 0.2–0.3 px, and the pose
/// from ~24 of them turns the board by ~0.1°. Every edge of every square and
/// marker carries information about the pose; this fit uses all of them.
#include <Eigen/Geometry>

#include <vector>

#include "io/types.h"

namespace breathcam {

/// An image averaged over frames (the board does not move): grey levels.
struct MeanImage {
  int width = 0, height = 0;
  std::vector<float> values;  ///< row-major
  /// Per pixel, 1 where some frame reached the sensor's top code (clipped:
  /// the model of the pattern does not hold there). Empty: none.
  std::vector<uint8_t> saturated;
  float at(int u, int v) const { return values[static_cast<size_t>(v) * width + u]; }
};

struct BoardAlignmentOptions {
  /// Sub-samples per pixel side: the model integrates the pattern over the
  /// pixel's area, then blurs it by the fitted optical blur. 3 leaves a
  /// quadrature error that turns an oblique far camera by ~0.02°.
  int subsamples = 5;
  /// Resolution at which the printed pattern is drawn for the model, px per m.
  double pattern_px_per_m = 4000;
  /// Pixels of the fit lie this far inside the printed area (in the image):
  /// the model's blur support must stay on the pattern.
  int edge_margin_px = 3;
  /// Fit the markers' pixels too (with their layout's scale free), not
  /// only the square grid's.
  bool fit_markers = false;
  /// Without the markers: pixels this close to one are left out, px.
  int marker_margin_px = 1;
  /// Iterations of the least-squares solver.
  int max_iterations = 40;
  /// Starting value of the optical blur σ, px (fitted).
  double initial_blur_sigma_px = 0.7;
  /// Estimate the pose's uncertainty (pose_covariance and the bounds).
  bool uncertainty = true;
  /// With it: also refit with subsamples − 2 and widen the bounds by how far
  /// the pose moves (the discretisation's error, common to every square).
  bool discretisation_check = true;
};

struct BoardAlignment {
  Eigen::Isometry3d world_to_camera = Eigen::Isometry3d::Identity();
  double blur_sigma_px = 0;  ///< fitted Gaussian blur of the optics
  double rms = 0;            ///< residual, grey levels
  double contrast = 0;       ///< fitted white − black at the board's centre, grey levels
  double marker_scale = 1;   ///< fitted layout scale of the markers against the squares
  int pixels = 0;            ///< pixels fitted
  /// Covariance of the pose's correction (rotation about the board's centre,
  /// mrad, then shift, mm; both in the camera frame), cluster-robust with
  /// the board's squares as clusters; zero when not estimated.
  Eigen::Matrix<double, 6, 6> pose_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  int clusters = 0;  ///< squares that held fitted pixels
  /// From it, bounds that hold at 95 %: on the rotation's angle (rad) and on
  /// the camera centre's displacement (m).
  double rotation_bound_rad = 0;
  double centre_bound_m = 0;
};

/// Refines `world_to_camera0` (e.g. from PnP on the corners) so that the
/// board (lying on z = 0, spec §1) drawn through the pose, integrated over
/// each pixel and blurred, matches `image` best, with the black and white
/// levels free to vary smoothly across the board (shading, vignetting).
/// Throws Error if too little of the board is in view.
BoardAlignment align_board(const MeanImage& image, const Intrinsics& intrinsics, const Board& board,
                           const Eigen::Isometry3d& world_to_camera0,
                           const BoardAlignmentOptions& options = {});

}  // namespace breathcam
