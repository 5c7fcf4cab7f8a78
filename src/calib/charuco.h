#pragma once
// OpenCV ChArUco objects for a Board (internal to calib and sim).
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>

#include "io/types.h"

namespace breathcam {

/// Predefined OpenCV dictionary by name ("DICT_5X5_100"); throws Error if unknown.
cv::Ptr<cv::aruco::Dictionary> charuco_dictionary(const std::string& name);
/// OpenCV 4.6 (old contrib API) board object for `board`.
cv::Ptr<cv::aruco::CharucoBoard> make_charuco_board(const Board& board);

}  // namespace breathcam
