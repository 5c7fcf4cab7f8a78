#pragma once
/// ChArUco corner detection in an IR (or grey) image.
#include <Eigen/Core>

#include <vector>

#include "io/types.h"

namespace breathcam {

struct CharucoDetection {
  int markers = 0;                       ///< ArUco markers decoded
  std::vector<int> ids;                  ///< chessboard corner ids (spec §1 numbering)
  std::vector<Eigen::Vector2d> corners;  ///< sub-pixel positions, pixel-centre convention
  int rejected = 0;  ///< corners OpenCV placed off the board's homography, dropped
};

struct CharucoOptions {
  /// Detect on an image enlarged this many times (bicubic): time-of-flight IR
  /// is low-resolution and small markers decode far more reliably enlarged
  /// (a Kinect v2 at 1 m: 14 of 17 markers at 1×, all 17 at 2×). 1 = off.
  int upsample = 2;
  /// A corner farther than this from the RANSAC homography of all corners
  /// (the board is flat) is dropped: OpenCV 4.6 misplaces some
  /// (opencv_contrib#3367). Generous enough for ordinary lens distortion.
  double max_homography_error_px = 1.0;
};

/// Detects the board's markers and interpolates its chessboard corners.
/// 16-bit images are scaled to 8 bits by their maximum first.
CharucoDetection detect_charuco(const GreyImage& image, const Board& board,
                                const CharucoOptions& options = {});

}  // namespace breathcam
