#include "calib/charuco_detect.h"

#include <algorithm>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/version.hpp>
#include <opencv2/imgproc.hpp>

#include "calib/charuco.h"

namespace breathcam {

namespace {
// OpenCV contrib 4.5.4 … 4.12 shifts refined ChArUco corners by +0.5 px
// (opencv/opencv#25539, fixed upstream by PR #28380): they call cornerSubPix
// on p − 0.5 and return its result + 0.5, though cornerSubPix converges to
// the true saddle point whatever the start. We undo the shift.
constexpr bool kCharucoHalfPixelBias =
    CV_VERSION_MAJOR == 4 && ((CV_VERSION_MINOR == 5 && CV_VERSION_REVISION >= 4) ||
                              (CV_VERSION_MINOR > 5 && CV_VERSION_MINOR < 13));
}  // namespace

CharucoDetection detect_charuco(const GreyImage& image, const Board& b,
                                const CharucoOptions& options) {
  cv::Mat grey(image.height, image.width, CV_8UC1);
  const double scale =
      image.bits == 8 ? 1.0
                      : 255.0 / std::max<uint16_t>(
                                    1, *std::max_element(image.values.begin(), image.values.end()));
  for (size_t i = 0; i < image.values.size(); ++i)
    grey.data[i] = static_cast<uint8_t>(std::min(255.0, image.values[i] * scale));
  if (options.upsample > 1)
    cv::resize(grey, grey, cv::Size(), options.upsample, options.upsample, cv::INTER_CUBIC);
  const auto board = make_charuco_board(b);
  std::vector<int> marker_ids;
  std::vector<std::vector<cv::Point2f>> markers;
  cv::aruco::detectMarkers(grey, board->dictionary, markers, marker_ids);
  CharucoDetection d;
  d.markers = static_cast<int>(marker_ids.size());
  if (marker_ids.empty()) return d;
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  cv::aruco::interpolateCornersCharuco(markers, marker_ids, grey, board, corners, ids);
  // Undo OpenCV's bias, then map pixel centres of the enlarged image back:
  // x = (x_up + 0.5) / s − 0.5.
  const float shift = kCharucoHalfPixelBias ? 0.5f : 0.0f;
  const float s = static_cast<float>(std::max(1, options.upsample));
  for (auto& c : corners)
    c = (c - cv::Point2f(shift, shift) + cv::Point2f(0.5f, 0.5f)) / s - cv::Point2f(0.5f, 0.5f);
  std::vector<uchar> keep(corners.size(), 1);
  if (corners.size() >= 6) {
    std::vector<cv::Point2f> plane;
    for (int id : ids)
      plane.emplace_back(board->chessboardCorners[id].x, board->chessboardCorners[id].y);
    const cv::Mat H =
        cv::findHomography(plane, corners, cv::RANSAC, options.max_homography_error_px, keep);
    if (H.empty()) keep.assign(corners.size(), 0);
  }
  for (size_t k = 0; k < corners.size(); ++k) {
    if (!keep[k]) {
      ++d.rejected;
      continue;
    }
    d.ids.push_back(ids[k]);
    d.corners.emplace_back(corners[k].x, corners[k].y);
  }
  return d;
}

}  // namespace breathcam
