#include <cmath>

#include "io/board_file.h"
#include "io/camera_file.h"
#include "io/session.h"
#include "io/volume_csv.h"
#include "test_util.h"

namespace breathcam {
namespace {

using test::expect_error;
using test::TempDir;
using test::write_text;

TEST(BoardFile, ReadsSpecExample) {
  TempDir dir;
  write_text(dir / "board.json",
             R"({"type": "charuco", "squares_x": 7, "squares_y": 5, "square_length_m": 0.04,
                 "marker_length_m": 0.03, "dictionary": "DICT_5X5_100"})");
  const Board b = read_board(dir / "board.json");
  EXPECT_EQ(b.squares_x, 7);
  EXPECT_EQ(b.squares_y, 5);
  EXPECT_DOUBLE_EQ(b.square_length_m, 0.04);
  EXPECT_DOUBLE_EQ(b.marker_length_m, 0.03);
  EXPECT_EQ(b.dictionary, "DICT_5X5_100");
  write_board(dir / "copy.json", b);
  const Board c = read_board(dir / "copy.json");
  EXPECT_EQ(c.dictionary, b.dictionary);
  EXPECT_DOUBLE_EQ(c.square_length_m, b.square_length_m);
}

TEST(BoardFile, BadJsonNamesFileAndLine) {
  TempDir dir;
  write_text(dir / "board.json", "{\"type\": \"charuco\",\n \"squares_x\": 7,,\n}");
  expect_error([&] { read_board(dir / "board.json"); }, {"board.json", "invalid JSON", "line 2"});
}

TEST(BoardFile, MissingAndWrongFields) {
  TempDir dir;
  write_text(dir / "board.json", R"({"type": "charuco", "squares_x": 7, "square_length_m": 0.04,
                                      "marker_length_m": 0.03, "dictionary": "DICT_5X5_100"})");
  expect_error([&] { read_board(dir / "board.json"); },
               {"board.json", "missing field 'squares_y'"});
  write_text(dir / "board.json",
             R"({"type": "charuco", "squares_x": 7, "squares_y": "5", "square_length_m": 0.04,
                                      "marker_length_m": 0.03, "dictionary": "DICT_5X5_100"})");
  expect_error([&] { read_board(dir / "board.json"); }, {"field 'squares_y' must be an integer"});
  write_text(dir / "board.json",
             R"({"type": "charuco", "squares_x": 7, "squares_y": 5, "square_length_m": 0.04,
                                      "marker_length_m": 0.03, "dictionary": "DICT_9X9_1"})");
  expect_error([&] { read_board(dir / "board.json"); }, {"dictionary", "DICT_9X9_1"});
}

TEST(IntrinsicsFile, RoundTripWithAndWithoutDistortion) {
  TempDir dir;
  Intrinsics in;
  in.width = 512;
  in.height = 424;
  in.fx = 365.1;
  in.fy = 364.9;
  in.cx = 256.3;
  in.cy = 208.7;
  write_intrinsics(dir / "a.json", in);
  Intrinsics r = read_intrinsics(dir / "a.json");
  EXPECT_EQ(r.width, 512);
  EXPECT_DOUBLE_EQ(r.fx, in.fx);
  EXPECT_DOUBLE_EQ(r.cy, in.cy);
  EXPECT_FALSE(r.distortion.has_value());
  in.distortion = std::vector<double>{0.09, -0.27, 0.001, -0.002, 0.1};
  write_intrinsics(dir / "b.json", in);
  r = read_intrinsics(dir / "b.json");
  ASSERT_TRUE(r.distortion.has_value());
  EXPECT_DOUBLE_EQ((*r.distortion)[4], 0.1);
  // The rational model's 8 coefficients come back as 8.
  in.distortion = std::vector<double>{0.54, -0.03, 0.0004, -0.0002, -0.0017, 0.88, 0.13, -0.01};
  write_intrinsics(dir / "c.json", in);
  r = read_intrinsics(dir / "c.json");
  ASSERT_TRUE(r.distortion.has_value());
  EXPECT_EQ(*r.distortion, *in.distortion);
}

// Found by fuzz_session_files (docs/recordings.md, "Fuzzing"): a number beyond
// double's range is nlohmann's out_of_range, not a parse_error; it escaped
// as an internal error.
TEST(JsonFiles, NumberOutOfRangeIsABadFile) {
  TempDir dir;
  write_text(dir / "i.json", R"({"width": 1e400, "height": 480, "intrinsic_matrix": []})");
  expect_error([&] { read_intrinsics(dir / "i.json"); }, {"i.json", "invalid JSON"});
  expect_error([&] { read_rig(dir / "i.json"); }, {"i.json", "invalid JSON"});
}

TEST(IntrinsicsFile, RefusesDistortionOpenCvCannotMean) {
  TempDir dir;
  const std::string head =
      R"({"width": 640, "height": 480, "intrinsic_matrix": [500, 0, 0, 0, 501, 0, 320, 240, 1], )";
  write_text(dir / "i.json", head + R"("distortion": [0.1, 0.2, 0.0, 0.0, 0.1, 0.2]})");
  expect_error([&] { read_intrinsics(dir / "i.json"); }, {"i.json", "6 coefficients", "4, 5, 8"});
  write_text(dir / "i.json",
             head + R"("distortion": [0.1, 0.2, 0, 0, 0.1, 0, 0, 0, 0, 0, 0, 0, 0.01, 0]})");
  expect_error([&] { read_intrinsics(dir / "i.json"); }, {"i.json", "tilted"});
}

TEST(IntrinsicsFile, ReadsOpen3dColumnMajorMatrix) {
  TempDir dir;
  write_text(
      dir / "i.json",
      R"({"width": 640, "height": 480, "intrinsic_matrix": [500, 0, 0, 0, 501, 0, 320, 240, 1]})");
  const Intrinsics r = read_intrinsics(dir / "i.json");
  EXPECT_DOUBLE_EQ(r.fx, 500);
  EXPECT_DOUBLE_EQ(r.fy, 501);
  EXPECT_DOUBLE_EQ(r.cx, 320);
  EXPECT_DOUBLE_EQ(r.cy, 240);
  write_text(
      dir / "i.json",
      R"({"width": 640, "height": 480, "intrinsic_matrix": [500, 0, 320, 0, 501, 240, 0, 0, 1]})");
  expect_error([&] { read_intrinsics(dir / "i.json"); }, {"i.json", "column-major"});
  write_text(dir / "i.json",
             R"({"width": 640, "intrinsic_matrix": [500, 0, 0, 0, 501, 0, 320, 240, 1]})");
  expect_error([&] { read_intrinsics(dir / "i.json"); }, {"i.json", "missing field 'height'"});
}

TEST(RigFile, RoundTripKeepsPosesExactly) {
  TempDir dir;
  Rig rig;
  CameraParameters c;
  c.intrinsics = {512, 424, 365, 365, 256, 212, std::nullopt};
  c.world_to_camera = Eigen::Translation3d(0.1, -0.2, 0.9) *
                      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  rig.cameras["cam0"] = c;
  rig.residual_mm["cam0"] = 0.42;
  write_rig(dir / "rig.json", rig);
  const Rig r = read_rig(dir / "rig.json");
  ASSERT_EQ(r.cameras.count("cam0"), 1u);
  EXPECT_LT((r.cameras.at("cam0").world_to_camera.matrix() - c.world_to_camera.matrix()).norm(),
            1e-15);
  EXPECT_DOUBLE_EQ(r.residual_mm.at("cam0"), 0.42);
  EXPECT_EQ(r.board.dictionary, rig.board.dictionary);
}

TEST(RigFile, RejectsNonRigidExtrinsicAndWrongFormat) {
  TempDir dir;
  Rig rig;
  CameraParameters c;
  c.intrinsics = {512, 424, 365, 365, 256, 212, std::nullopt};
  c.world_to_camera.matrix()(0, 0) = 2.0;  // scaled: not a rigid transform
  rig.cameras["cam1"] = c;
  write_rig(dir / "rig.json", rig);
  expect_error([&] { read_rig(dir / "rig.json"); },
               {"rig.json", "cameras.cam1.extrinsic", "rigid"});
  write_text(dir / "rig2.json", R"({"format": "breathcam-session", "version": 1})");
  expect_error([&] { read_rig(dir / "rig2.json"); },
               {"rig2.json", "field 'format'", "breathcam-rig"});
}

TEST(ReferenceFile, MissingField) {
  TempDir dir;
  write_text(dir / "reference.json", R"({"vt_ml": 500, "rr_bpm": 20})");
  expect_error([&] { read_reference(dir / "reference.json"); },
               {"reference.json", "missing field 'it_s'"});
}

TEST(VolumeCsv, RoundTripAndErrors) {
  TempDir dir;
  write_volume_csv(dir / "v.csv", {{0.0, 1000.25}, {0.033333, 1001.5}});
  const auto v = read_volume_csv(dir / "v.csv");
  ASSERT_EQ(v.size(), 2u);
  EXPECT_NEAR(v[1].t_s, 0.033333, 1e-9);
  EXPECT_NEAR(v[1].volume_ml, 1001.5, 1e-9);
  write_text(dir / "w.csv", "time,vol\n0,1\n");
  expect_error([&] { read_volume_csv(dir / "w.csv"); }, {"w.csv:1", "t_s,volume_ml"});
  write_text(dir / "x.csv", "t_s,volume_ml\n0,1\n0.1,abc\n");
  expect_error([&] { read_volume_csv(dir / "x.csv"); }, {"x.csv:3", "volume_ml"});
}

}  // namespace
}  // namespace breathcam
