#include "io/session.h"

#include <filesystem>

#include "io/camera_file.h"
#include "io/frame_source.h"
#include "io/png.h"
#include "io/session_writer.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace breathcam {
namespace {

using test::expect_error;
using test::TempDir;
using test::write_text;

Intrinsics small_intrinsics() {
  return {32, 24, 30, 30, 16, 12, std::nullopt};
}

DepthImage flat(uint16_t mm) {
  DepthImage d;
  d.width = 32;
  d.height = 24;
  d.mm.assign(32 * 24, mm);
  return d;
}

// Two unsynchronised cameras: cam0 at 0, 0.1, 0.2 s; cam1 at 0.05, 0.1, 0.25 s.
void write_two_camera_session(const std::string& dir, bool with_ir = false) {
  SessionWriterOptions o;
  o.notes = "unit test";
  Roi roi;
  roi.min = {0, -0.3, -0.01};
  roi.max = {0.3, 0, 0.2};
  o.roi = roi;
  SessionWriter w(dir, {"cam0", "cam1"}, {small_intrinsics(), small_intrinsics()}, o);
  const double t0[] = {0.0, 0.1, 0.2}, t1[] = {0.05, 0.1, 0.25};
  for (int i = 0; i < 3; ++i) {
    w.add_depth(0, i, t0[i], flat(static_cast<uint16_t>(1000 + i)));
    w.add_depth(1, i, t1[i], flat(static_cast<uint16_t>(2000 + i)));
    if (with_ir) {
      GreyImage g;
      g.width = 32;
      g.height = 24;
      g.values.assign(32 * 24, static_cast<uint16_t>(10 + i));
      w.add_ir(0, i, t0[i], g);
    }
  }
  w.finish();
}

TEST(Session, WrittenSessionReadsBackIdentical) {
  TempDir dir;
  write_two_camera_session(dir.str(), true);
  const Session s = open_session(dir.str());
  ASSERT_EQ(s.cameras.size(), 2u);
  EXPECT_EQ(s.cameras[1].name, "cam1");
  EXPECT_EQ(s.notes, "unit test");
  ASSERT_TRUE(s.roi.has_value());
  EXPECT_DOUBLE_EQ(s.roi->min.y(), -0.3);
  EXPECT_EQ(s.cameras[0].intrinsics.width, 32);
  EXPECT_EQ(s.cameras[0].ir.size(), 3u);
  EXPECT_TRUE(s.cameras[1].ir.empty());

  auto src = open_session_source(s);
  EXPECT_EQ(src->size_hint(), 6);
  // Capture-time order across cameras; the tie at 0.1 s goes to cam0.
  const int cams[] = {0, 1, 0, 1, 0, 1};
  const uint16_t values[] = {1000, 2000, 1001, 2001, 1002, 2002};
  for (int k = 0; k < 6; ++k) {
    auto f = src->next();
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->camera, cams[k]);
    EXPECT_EQ(f->depth.mm, flat(values[k]).mm);
    EXPECT_EQ(f->ir.has_value(), cams[k] == 0);
  }
  EXPECT_FALSE(src->next().has_value());
}

TEST(Session, ReadsReference) {
  TempDir dir;
  write_two_camera_session(dir.str());
  write_reference(dir / "reference.json", {500, 20, 0.9});
  const Session s = open_session(dir.str());
  ASSERT_TRUE(s.reference.has_value());
  EXPECT_DOUBLE_EQ(s.reference->it_s, 0.9);
}

TEST(Session, MissingSessionJson) {
  TempDir dir;
  expect_error([&] { open_session(dir.str()); }, {"session.json is missing"});
  expect_error([&] { open_session(dir / "nope"); }, {"nope", "does not exist"});
}

TEST(Session, CameraListedWithoutFolder) {
  TempDir dir;
  write_two_camera_session(dir.str());
  fs::remove_all(dir / "cam1");
  expect_error([&] { open_session(dir.str()); },
               {"session.json", "camera \"cam1\"", "does not exist"});
}

TEST(Session, IndexLinePointsToMissingFile) {
  TempDir dir;
  write_two_camera_session(dir.str());
  fs::remove(dir / "cam1/depth/000001.png");
  expect_error([&] { open_session(dir.str()); },
               {"cam1/depth.txt:4", "000001.png", "does not exist"});
}

TEST(Session, BadSessionJson) {
  TempDir dir;
  write_two_camera_session(dir.str());
  write_text(dir / "session.json", R"({"format": "breathcam-session", "version": 1})");
  expect_error([&] { open_session(dir.str()); }, {"session.json", "'cameras'"});
  write_text(dir / "session.json",
             R"({"format": "breathcam-session", "version": 2, "cameras": ["cam0"]})");
  expect_error([&] { open_session(dir.str()); }, {"session.json", "'version' is 2"});
  write_text(dir / "session.json",
             R"({"format": "breathcam-session", "version": 1, "cameras": ["cam0"],
                                         "roi": {"min": [0, 0, 0], "max": [0.1, 0.1]}})");
  expect_error([&] { open_session(dir.str()); }, {"session.json", "roi.max", "3 numbers"});
}

TEST(Session, NonIncreasingTimestamps) {
  TempDir dir;
  write_two_camera_session(dir.str());
  write_text(dir / "cam0/depth.txt",
             "0.0 depth/000000.png\n0.2 depth/000001.png\n0.1 depth/000002.png\n");
  expect_error([&] { open_session(dir.str()); }, {"cam0/depth.txt:3", "strictly increase"});
}

TEST(Session, WrongImageSizeNamesFrameFile) {
  TempDir dir;
  write_two_camera_session(dir.str());
  DepthImage big;
  big.width = 64;
  big.height = 48;
  big.mm.assign(64 * 48, 5);
  write_depth_png(dir / "cam1/depth/000000.png", big);
  auto src = open_session_source(open_session(dir.str()));
  src->next();  // cam0 frame 0
  expect_error([&] { src->next(); }, {"cam1/depth/000000.png", "expected 32×24, got 64×48"});
}

TEST(Session, TruncatedFrameNamesFile) {
  TempDir dir;
  write_two_camera_session(dir.str());
  fs::resize_file(dir / "cam0/depth/000000.png", 30);
  auto src = open_session_source(open_session(dir.str()));
  expect_error([&] { src->next(); }, {"cam0/depth/000000.png", "truncated"});
}

TEST(MergeByTime, OrdersAcrossCamerasWithTiesToLowerCamera) {
  const auto order = merge_by_time({{0.0, 1.0, 2.0}, {0.5, 1.0}, {}});
  const std::vector<std::pair<int, int64_t>> expected{{0, 0}, {1, 0}, {0, 1}, {1, 1}, {0, 2}};
  EXPECT_EQ(order, expected);
}

}  // namespace
}  // namespace breathcam
