#include "calib/board_geometry.h"

#include <opencv2/aruco/charuco.hpp>

#include "calib/charuco.h"
#include "test_util.h"

namespace breathcam {
namespace {

// Spec §1: corner k at ((k % (sx-1) + 1)·L, −(k / (sx-1) + 1)·L, 0), i.e. the
// OpenCV board frame turned 180° about x.
TEST(BoardGeometry, CornersFollowSpecAndOpenCv) {
  Board b;
  const auto corners = board_corners_world(b);
  ASSERT_EQ(corners.size(), 24u);
  EXPECT_NEAR(corners[0].x(), 0.04, 1e-12);
  EXPECT_NEAR(corners[0].y(), -0.04, 1e-12);
  EXPECT_NEAR(corners[7].x(), 0.08, 1e-12);
  EXPECT_NEAR(corners[7].y(), -0.08, 1e-12);
  const auto cv_board = make_charuco_board(b);
  ASSERT_EQ(cv_board->chessboardCorners.size(), corners.size());
  for (size_t k = 0; k < corners.size(); ++k) {
    const cv::Point3f p = cv_board->chessboardCorners[k];
    EXPECT_NEAR(corners[k].x(), p.x, 1e-6);
    EXPECT_NEAR(corners[k].y(), -p.y, 1e-6);
    EXPECT_NEAR(corners[k].z(), -p.z, 1e-6);
  }
}

TEST(BoardGeometry, DrawnBoardHasRequestedScale) {
  Board b;
  const BoardImage img = draw_board(b, 2000);
  EXPECT_EQ(img.width, 560);
  EXPECT_EQ(img.height, 400);
  // Square (0, 0) is black in OpenCV's ChArUco layout; square (1, 0) holds a marker on white.
  EXPECT_LT(img.pixels[40 * img.width + 40], 50);
  EXPECT_GT(img.pixels[img.width * 5 + 80 + 5], 200);
}

TEST(BoardGeometry, TooManySquaresForDictionary) {
  Board b;
  b.squares_x = 20;
  b.squares_y = 20;
  b.dictionary = "DICT_4X4_50";
  test::expect_error([&] { make_charuco_board(b); }, {"200 markers", "DICT_4X4_50"});
}

}  // namespace
}  // namespace breathcam
