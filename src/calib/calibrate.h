#pragma once
/// Camera poses in the board's world frame (spec §1) from a calibration
/// session: the board lying on the mattress, seen in IR (or colour) and depth.
#include <functional>
#include <string>
#include <vector>

#include "calib/board_alignment.h"
#include "calib/camera_overlap.h"
#include "io/frame_source.h"
#include "io/types.h"

namespace breathcam {

enum class CalibrationMethod {
  /// The printed pattern (squares and markers) fitted to the IR image over
  /// every pixel of the board, started from PnP on the corners
  /// (board_alignment.h). Depth checks the board's size. The default.
  Pattern,
  /// Corner rays (image) meet the board plane, then Procrustes. The plane's
  /// tilt comes from depth; its distance from depth and from the board's
  /// known size, weighed by their uncertainties.
  Combined,
  /// The paper's: corners lifted by the depth under them, then Procrustes.
  Depth,
  /// Image only: perspective-n-point on the corners.
  Pnp,
};

/// "pattern", "combined", "depth" or "pnp"; throws Error otherwise.
CalibrationMethod parse_calibration_method(const std::string& name);
const char* to_string(CalibrationMethod m);

struct CalibrationOptions {
  CalibrationMethod method = CalibrationMethod::Pattern;
  /// Distinct ChArUco corners a camera must see for a reliable pose.
  int min_corners = 8;
  /// Depth and image disagreeing on the board's size by more than this
  /// (3 %) means the board file does not match the printed board.
  double max_scale_error = 0.03;
  /// Depth pixels this far inside the printed squares fit the board plane, m.
  double plane_inset_m = 0.01;
  /// Use at most this many frames per camera (0 = all).
  int max_frames = 0;
  /// Combined: σ of the depth offset common to a whole image (a Kinect v2
  /// drifts by a few mm with temperature), mm. Weighs depth's board distance
  /// against the distance the board's size gives.
  double depth_offset_sigma_mm = 2.0;
  /// Pattern: the fit of the printed pattern to the image.
  BoardAlignmentOptions alignment;
};

/// What calibration found for one camera.
struct CameraCalibration {
  std::string name;
  CameraParameters parameters;
  int frames_total = 0;      ///< frames of this camera in the session
  int frames_used = 0;       ///< frames in which the board was found
  int markers_max = 0;       ///< most ArUco markers decoded in one frame
  int corners = 0;           ///< distinct ChArUco corners used
  int corners_rejected = 0;  ///< corner detections dropped as misplaced
  double residual_mm = 0;    ///< RMS corner distance after the fit (spec §4)
  double plane_rms_mm = 0;   ///< depth scatter about the fitted board plane (0 for pnp)
  /// Combined, pattern: how much farther depth puts the board than the image does, mm.
  double depth_offset_mm = 0;
  /// Combined: weight of the board's size in the board's distance (the rest: depth).
  double size_weight = 0;
  double height_m = 0;        ///< camera centre above the mattress
  double distance_m = 0;      ///< camera centre to the board centre
  double view_angle_deg = 0;  ///< optical axis below the mattress plane (90 = straight down)
  /// Pattern: the fit of the printed pattern (see BoardAlignment).
  double pattern_rms = 0;       ///< residual, grey levels
  double pattern_contrast = 0;  ///< white − black, grey levels
  double blur_px = 0;           ///< fitted optical blur σ
  int pattern_pixels = 0;
  /// Pattern: how far the pose can be off, at 95 % confidence: its rotation
  /// (°) and the camera centre (mm), from the fit's cluster-robust covariance
  /// (BoardAlignment; docs/calibration.md). 0 when not estimated.
  double rotation_bound_deg = 0;
  double centre_bound_mm = 0;
};

struct CalibrationResult {
  Rig rig;
  std::vector<CameraCalibration> cameras;
  std::vector<MeanDepth> mean_depth;  ///< per camera, in the source's camera order
};

/// Calibrates every camera of `source`. Throws Error naming the camera (and
/// the frames tried) when a camera cannot be calibrated; no partial rig.
/// progress(frames_read, frames_total) is called as frames are read.
CalibrationResult calibrate(FrameSource& source, const Board& board,
                            const CalibrationOptions& options = {},
                            const std::function<void(int64_t, int64_t)>& progress = {});

}  // namespace breathcam
