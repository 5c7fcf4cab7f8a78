#include "calib/board_geometry.h"

#include <opencv2/core.hpp>

#include "calib/charuco.h"
#include "io/error.h"

namespace breathcam {

cv::Ptr<cv::aruco::Dictionary> charuco_dictionary(const std::string& name) {
  static const std::pair<const char*, int> names[] = {
      {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
      {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
      {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
      {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
      {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
      {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
      {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
      {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
      {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
      {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
      {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
      {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
      {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
      {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
      {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
      {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
      {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
      {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
      {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
      {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
      {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11}};
  for (const auto& [n, id] : names)
    if (name == n) return cv::aruco::getPredefinedDictionary(id);
  throw Error("board: dictionary \"" + name + "\" is not an OpenCV predefined dictionary");
}

cv::Ptr<cv::aruco::CharucoBoard> make_charuco_board(const Board& b) {
  auto dict = charuco_dictionary(b.dictionary);
  const int markers = (b.squares_x * b.squares_y) / 2;
  if (markers > dict->bytesList.rows)
    throw Error("board: " + std::to_string(b.squares_x) + "×" + std::to_string(b.squares_y) +
                " squares need " + std::to_string(markers) + " markers but " + b.dictionary +
                " has only " + std::to_string(dict->bytesList.rows));
  return cv::aruco::CharucoBoard::create(b.squares_x, b.squares_y,
                                         static_cast<float>(b.square_length_m),
                                         static_cast<float>(b.marker_length_m), dict);
}

std::vector<Eigen::Vector3d> board_corners_world(const Board& b) {
  std::vector<Eigen::Vector3d> out;
  const int nx = b.squares_x - 1, ny = b.squares_y - 1;
  for (int k = 0; k < nx * ny; ++k)
    out.emplace_back((k % nx + 1) * b.square_length_m, -(k / nx + 1) * b.square_length_m, 0.0);
  return out;
}

Eigen::Vector3d board_center_world(const Board& b) {
  return {0.5 * b.squares_x * b.square_length_m, -0.5 * b.squares_y * b.square_length_m, 0.0};
}

BoardImage draw_board(const Board& b, double px_per_m) {
  auto board = make_charuco_board(b);
  BoardImage img;
  img.px_per_m = px_per_m;
  img.width = static_cast<int>(std::lround(b.squares_x * b.square_length_m * px_per_m));
  img.height = static_cast<int>(std::lround(b.squares_y * b.square_length_m * px_per_m));
  cv::Mat m;
  board->draw(cv::Size(img.width, img.height), m, 0, 1);
  if (m.cols != img.width || m.rows != img.height || m.type() != CV_8UC1)
    throw Error("board: OpenCV drew an unexpected board image");
  img.pixels.assign(m.datastart, m.dataend);
  return img;
}

}  // namespace breathcam
