#include "calib/board_pattern.h"

#include <gtest/gtest.h>

#include "calib/board_geometry.h"
#include "sim/presets.h"

namespace breathcam {
namespace {

// The grid's edges lie where the board file puts them, at any raster
// resolution (even where a square is not a whole number of raster pixels).
TEST(BoardPattern, EdgesWhereTheBoardFileSaysAtAnyResolution) {
  const Board b = sim::default_board();  // 60 mm squares, 45 mm markers
  for (double ppm : {4000.0, 3333.0}) {
    const BoardPattern p = make_board_pattern(b, ppm);
    // Square (0, 0) is black in OpenCV's layout, (1, 0) white with a marker.
    EXPECT_LT(p.albedo(0.03, 0.003), 0.02) << ppm;
    EXPECT_GT(p.albedo(0.09, 0.003), 0.98) << ppm;
    // Across the edge x = 0.06 m, 3 mm from the board's top edge (clear of
    // the markers): half way at the edge, linear within a raster pixel.
    EXPECT_NEAR(p.albedo(0.06, 0.003), 0.5, 0.02) << ppm;
    EXPECT_NEAR(p.albedo(0.06 + 0.25 / ppm, 0.003), 0.75, 0.05) << ppm;
  }
}

// Markers: black border cells, and only in white squares.
TEST(BoardPattern, MarkersInTheWhiteSquares) {
  const Board b = sim::default_board();
  const BoardPattern p = make_board_pattern(b, 4000);
  const double margin = 0.5 * (b.square_length_m - b.marker_length_m);
  const double cell = b.marker_length_m / 6;  // 4 × 4 bits and a black border
  // The border of the marker in square (1, 0).
  EXPECT_LT(p.albedo(0.06 + margin + 0.5 * cell, margin + 0.5 * cell), 0.02);
  EXPECT_TRUE(p.near_marker(0.06 + margin + 0.5 * cell, margin + 0.5 * cell, 0));
  EXPECT_FALSE(p.near_marker(0.06 + 0.5 * margin, 0.5 * margin, 0));
  EXPECT_TRUE(p.near_marker(0.06 + 0.5 * margin, 0.5 * margin, 0.5 * margin + 1e-4));
  EXPECT_FALSE(p.near_marker(0.03, 0.03, 0));  // a black square holds none
  // The drawing agrees with OpenCV's at every cell centre of every marker.
  const BoardImage drawn = draw_board(b, 4000);
  int cells = 0, agree = 0;
  for (int j = 0; j < b.squares_y; ++j)
    for (int i = 0; i < b.squares_x; ++i)
      for (int cy = 0; cy < 6; ++cy)
        for (int cx = 0; cx < 6; ++cx) {
          const double bx = i * b.square_length_m + margin + (cx + 0.5) * cell,
                       by = j * b.square_length_m + margin + (cy + 0.5) * cell;
          const int u = static_cast<int>(bx * 4000), v = static_cast<int>(by * 4000);
          const bool white_cv = drawn.pixels[static_cast<size_t>(v) * drawn.width + u] > 127;
          ++cells;
          agree += white_cv == (p.albedo(bx, by) > 0.5);
        }
  EXPECT_EQ(agree, cells);
}

}  // namespace
}  // namespace breathcam
