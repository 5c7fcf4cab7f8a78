#pragma once
/// The printed face of a ChArUco board at its nominal geometry: the square
/// grid and the markers' cells, as rasters a bilinear lookup reads with every
/// edge where the board file puts it (coverage-antialiased), in board
/// coordinates (bx, by) = (x, −y) of the world frame (spec §1), metres.
#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "io/types.h"

namespace breathcam {

struct BoardPattern {
  double px_per_m = 0;
  int width = 0, height = 0;      ///< raster size (the printed area)
  std::vector<uint8_t> squares;   ///< the grid: 0 black … 255 white
  std::vector<uint8_t> markers;   ///< the markers alone, on white
  Eigen::Vector2d centre{0, 0};   ///< of the printed area
  double square = 0, marker = 0;  ///< lengths, m
  int squares_x = 0, squares_y = 0;
  bool even_white = false;  ///< squares whose index sum is even are white (hold markers)

  /// Reflectance (0 black … 1 white) at (bx, by); paper outside. The marker
  /// layout is scaled by `marker_scale` about the centre.
  float albedo(double bx, double by, double marker_scale = 1) const;
  /// Within `grow` (m) of a marker's printed area.
  bool near_marker(double bx, double by, double grow) const;
};

/// Draws `board` at `px_per_m`. Which squares are black and each marker's
/// bits are read off OpenCV's own drawing at the cells' centres (its layout
/// and bit order, not its edge positions: OpenCV places markers up to a
/// drawing pixel off). Throws Error for a board OpenCV cannot make.
BoardPattern make_board_pattern(const Board& board, double px_per_m);

}  // namespace breathcam
