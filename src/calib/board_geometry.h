#pragma once
/// Geometry of the ChArUco board in the world frame (spec §1).
#include <Eigen/Core>

#include <vector>

#include "io/types.h"

namespace breathcam {

/// Chessboard corner k of the board in world metres:
/// ((k % (sx-1) + 1)·L, −(k / (sx-1) + 1)·L, 0). Returns (sx−1)(sy−1) points.
std::vector<Eigen::Vector3d> board_corners_world(const Board& board);

/// Centre of the board's printed area in world metres (on z = 0).
Eigen::Vector3d board_center_world(const Board& board);

/// Renders the printed board face (squares and markers, no margin) as an 8-bit
/// image with `px_per_m` pixels per metre: row-major, width = sx·L·px_per_m.
/// Image pixel (i, j) covers board coordinates [i, i+1)/px_per_m × [j, j+1)/px_per_m.
struct BoardImage {
  int width = 0, height = 0;
  double px_per_m = 0;
  std::vector<uint8_t> pixels;
};
BoardImage draw_board(const Board& board, double px_per_m);

}  // namespace breathcam
