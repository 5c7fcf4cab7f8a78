#include "io/bag_recording.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/realsense_bag_writer.h"
#include "io/recording_session.h"
#include "io/session_to_bag.h"
#include "io/session_writer.h"
#include "test_util.h"

namespace breathcam {
namespace {

using test::expect_error;
using test::SyntheticBag;
using test::SyntheticImage;
using test::TempDir;

namespace fs = std::filesystem;

std::vector<Frame> read_all(FrameSource& src) {
  std::vector<Frame> frames;
  while (auto f = src.next()) frames.push_back(std::move(*f));
  return frames;
}

bool any_contains(const std::vector<std::string>& lines, const std::string& part) {
  for (const auto& l : lines)
    if (l.find(part) != std::string::npos) return true;
  return false;
}

// clang-format off
// ---------------------------------------------------------------------------
// The RealSense fixture (librealsense's unit-test recording of a D435).
// Every figure below was read independently with Debian's python3-rosbag, in
// ../shared/fixtures/realsense:
//   /usr/bin/python3 -c 'import rosbag, array
//   b = rosbag.Bag("single_depth_color_640x480.bag")
//   for _, m, t in b.read_messages(topics=["/device_0/sensor_0/Depth_0/image/data"]):
//       a = array.array("H", m.data); s = m.header.stamp
//       print(repr(s.to_sec()), m.encoding, m.width, m.height, len([x for x in a if x]), sum(a),
//             [a[v * m.width + u] for u, v in [(0,0),(320,240),(100,200),(500,100),(639,479),(200,400)]])
//   for _, m, t in b.read_messages(topics=["/device_0/sensor_0/Depth_0/info/camera_info"]):
//       print([repr(k) for k in m.K], list(m.D), m.distortion_model, m.width, m.height)
//   for _, m, t in b.read_messages(topics=["/device_0/sensor_0/option/Depth Units/value"]):
//       print(repr(m.data))'
// which printed
//   360.815089 mono16 640 480 286520 357542766 [0, 1536, 1690, 564, 0, 1756]
//   360.981765 mono16 640 480 286603 358061319 [0, 1540, 1732, 564, 0, 1722]
//   ['390.43145751953125', '0.0', '331.38787841796875', '0.0', '390.43145751953125',
//    '242.18734741210938', '0.0', '0.0', '1.0'] [0.0, 0.0, 0.0, 0.0, 0.0] Brown Conrady 640 480
//   0.0010000000474974513
// The chunk layout, from python3-rosbag's reader:
//   /usr/bin/python3 -c 'import rosbag; b = rosbag.Bag("single_depth_color_640x480.bag")
//   print(b._index_data_pos, b.size)
//   for c in b._chunks: b._file.seek(c.pos); h = b._reader.read_chunk_header(); print(c.pos, h.data_pos + h.compressed_size)'
// printed "997561 1034082", "4117 751895", "756751 996837": chunk 1 (the first
// depth frame, colour, camera_info, options) at byte 4117, its data ending at
// 751895; chunk 2 (the second depth frame) at 756751, ending at 996837; the
// index from 997561; 1034082 bytes in all.
// ---------------------------------------------------------------------------
// clang-format on

#ifndef BREATHCAM_FIXTURES_DIR
#define BREATHCAM_FIXTURES_DIR ""
#endif

class RealSenseFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = std::string(BREATHCAM_FIXTURES_DIR) + "/realsense/single_depth_color_640x480.bag";
    if (!fs::exists(path_)) GTEST_SKIP() << "fixture absent: " << path_;
  }
  std::string path_;
};

TEST_F(RealSenseFixture, FramesTimesValuesAndIntrinsicsAsPythonRosbagReadsThem) {
  auto src = open_bag_recording(path_);
  ASSERT_EQ(src->cameras().size(), 1u);
  const CameraInfo& cam = src->cameras()[0];
  EXPECT_EQ(cam.name, "single_depth_color_640x480");
  EXPECT_EQ(cam.intrinsics.width, 640);
  EXPECT_EQ(cam.intrinsics.height, 480);
  EXPECT_EQ(cam.intrinsics.fx, 390.43145751953125);
  EXPECT_EQ(cam.intrinsics.fy, 390.43145751953125);
  EXPECT_EQ(cam.intrinsics.cx, 331.38787841796875);
  EXPECT_EQ(cam.intrinsics.cy, 242.18734741210938);
  EXPECT_FALSE(cam.intrinsics.distortion.has_value());  // Brown Conrady, all zero
  EXPECT_EQ(src->size_hint(), 2);

  const auto frames = read_all(*src);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_TRUE(src->warnings().empty()) << src->warnings().front();
  const double t[2] = {360.815089, 360.981765};
  const int nonzero[2] = {286520, 286603};
  const int64_t sum[2] = {357542766, 358061319};
  const int pixels[6][2] = {{0, 0}, {320, 240}, {100, 200}, {500, 100}, {639, 479}, {200, 400}};
  const uint16_t values[2][6] = {{0, 1536, 1690, 564, 0, 1756}, {0, 1540, 1732, 564, 0, 1722}};
  for (int k = 0; k < 2; ++k) {
    const Frame& f = frames[k];
    EXPECT_EQ(f.camera, 0);
    EXPECT_EQ(f.index, k);
    EXPECT_EQ(f.t_s, t[k]);
    EXPECT_EQ(f.depth.width, 640);
    EXPECT_EQ(f.depth.height, 480);
    EXPECT_FALSE(f.ir.has_value());  // the recording has no IR stream
    int n = 0;
    int64_t s = 0;
    for (uint16_t mm : f.depth.mm) n += mm > 0, s += mm;
    EXPECT_EQ(n, nonzero[k]);
    EXPECT_EQ(s, sum[k]);  // depth units 0.001 m: the values pass unchanged
    for (int p = 0; p < 6; ++p)
      EXPECT_EQ(f.depth.at(pixels[p][0], pixels[p][1]), values[k][p]) << "frame " << k;
  }
  EXPECT_FALSE(src->next().has_value());
}

TEST_F(RealSenseFixture, CameraNameFromOptions) {
  RecordingOptions o;
  o.camera_name = "left";
  EXPECT_EQ(open_bag_recording(path_, o)->cameras()[0].name, "left");
}

// A copy cut at a byte offset keeps the frames of its complete chunks.
TEST_F(RealSenseFixture, CutShortKeepsTheCompleteFramesWithAWarning) {
  TempDir dir;
  std::ifstream in(path_, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const auto whole = read_all(*open_bag_recording(path_));
  // offset → frames kept: in the index at the end, at its start, in chunk 2,
  // just after chunk 1.
  const std::pair<size_t, size_t> cuts[] = {
      {1034000, 2}, {997561, 2}, {900000, 1}, {751900, 1}, {756760, 1}};
  for (const auto& [cut, kept] : cuts) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    const std::string p = dir / ("cut" + std::to_string(cut) + ".bag");
    std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(cut));
    auto src = open_bag_recording(p);
    EXPECT_EQ(src->size_hint(), static_cast<int64_t>(kept));
    const auto frames = read_all(*src);
    ASSERT_EQ(frames.size(), kept);
    for (size_t k = 0; k < kept; ++k) {
      EXPECT_EQ(frames[k].t_s, whole[k].t_s);
      EXPECT_EQ(frames[k].depth.mm, whole[k].depth.mm);
    }
    EXPECT_EQ(src->cameras()[0].intrinsics.fx, 390.43145751953125);
    ASSERT_EQ(src->warnings().size(), 1u);
    const std::string& w = src->warnings()[0];
    EXPECT_NE(w.find(p), std::string::npos) << w;
    EXPECT_NE(w.find("cut short"), std::string::npos) << w;
    EXPECT_NE(w.find("of " + std::to_string(cut)), std::string::npos) << w;
    EXPECT_NE(w.find(std::to_string(kept) + " depth frame"), std::string::npos) << w;
    EXPECT_NE(w.find(kept == 2 ? "360.981765 s" : "360.815089 s"), std::string::npos) << w;
  }
  // Cut inside the first chunk, or inside the bag's header: nothing to read.
  for (size_t cut : {751000, 300000, 5000, 50}) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    const std::string p = dir / ("cut" + std::to_string(cut) + ".bag");
    std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(cut));
    expect_error([&] { open_bag_recording(p); }, {p, "no complete depth frame before the cut",
                                                  "cut short", std::to_string(cut) + " bytes"});
  }
}

// ---------------------------------------------------------------------------
// Bags written here with librosbag in the RealSense layout.
// ---------------------------------------------------------------------------

SyntheticBag five_frames() {
  SyntheticBag b;
  // Stamps 1.0, 1.2, 1.1, 1.2 (again), 1.3 s: one out of order, one duplicate.
  b.depth = {{1, 0, 100},
             {1, 200000000, 300},
             {1, 100000000, 200},
             {1, 200000000, 900},
             {1, 300000000, 400}};
  return b;
}

void expect_synthetic(const Frame& f, const SyntheticImage& s, int w, int h) {
  ASSERT_EQ(f.depth.width, w);
  ASSERT_EQ(f.depth.height, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) ASSERT_EQ(f.depth.at(u, v), s.value(u, v)) << u << "," << v;
}

TEST(BagRecording, RoundTripSortsAndDropsDuplicateStamps) {
  TempDir dir;
  const SyntheticBag b = five_frames();
  write_synthetic_bag(dir / "cam3.bag", b);
  auto src = open_bag_recording(dir / "cam3.bag");
  EXPECT_EQ(src->cameras()[0].name, "cam3");
  const Intrinsics& in = src->cameras()[0].intrinsics;
  EXPECT_EQ(in.width, 8);
  EXPECT_EQ(in.height, 6);
  EXPECT_EQ(in.fx, 400.5);
  EXPECT_EQ(in.fy, 401.25);
  EXPECT_EQ(in.cx, 3.25);
  EXPECT_EQ(in.cy, 2.75);
  EXPECT_EQ(src->size_hint(), 4);
  const auto frames = read_all(*src);
  ASSERT_EQ(frames.size(), 4u);
  const int order[4] = {0, 2, 1, 4};  // the duplicate (written fourth) dropped, the first kept
  for (int k = 0; k < 4; ++k) {
    SCOPED_TRACE("frame " + std::to_string(k));
    EXPECT_EQ(frames[k].index, k);
    EXPECT_EQ(frames[k].t_s, b.depth[order[k]].sec + b.depth[order[k]].nsec / 1e9);
    expect_synthetic(frames[k], b.depth[order[k]], 8, 6);
  }
  ASSERT_EQ(src->warnings().size(), 2u);
  EXPECT_TRUE(any_contains(src->warnings(), "sorted by header stamp"));
  EXPECT_TRUE(any_contains(src->warnings(), "1 depth frame dropped"));
  EXPECT_TRUE(any_contains(src->warnings(), "1.200000 s"));
}

TEST(BagRecording, DepthUnitsConvertToMillimetres) {
  TempDir dir;
  SyntheticBag b;
  b.width = 4;
  b.height = 2;
  b.depth = {{5, 0, 40000}};
  b.depth_units = 0.0001f;  // 0.1 mm per unit (as a D405 records)
  write_synthetic_bag(dir / "a.bag", b);
  auto f = open_bag_recording(dir / "a.bag")->next();
  ASSERT_TRUE(f);
  // Row 1: raw 40007..40010 → 4000.7..4001.0 mm, rounded.
  EXPECT_EQ(f->depth.at(0, 1), 4001);
  EXPECT_EQ(f->depth.at(3, 1), 4001);
  EXPECT_EQ(f->depth.at(0, 0), 0);

  b.depth_units = 0.002f;  // 2 mm per unit: 80 m does not fit, becomes no measurement
  b.depth = {{5, 0, 1000}};
  write_synthetic_bag(dir / "b.bag", b);
  auto src = open_bag_recording(dir / "b.bag");
  f = src->next();
  EXPECT_EQ(f->depth.at(1, 1), 2016);  // raw 1008
  EXPECT_TRUE(src->warnings().empty());
  b.depth = {{5, 0, 40000}};
  write_synthetic_bag(dir / "c.bag", b);
  src = open_bag_recording(dir / "c.bag");
  f = src->next();
  EXPECT_EQ(f->depth.at(1, 1), 0);
  EXPECT_TRUE(any_contains(src->warnings(), "beyond 65535 mm"));

  b.depth_units = 0.001f;
  b.big_endian = true;  // is_bigendian = 1: bytes swapped back
  write_synthetic_bag(dir / "be.bag", b);
  EXPECT_EQ(open_bag_recording(dir / "be.bag")->next()->depth.at(1, 1), 40008);
  b.depth_units = 0.0001f;
  write_synthetic_bag(dir / "be2.bag", b);
  EXPECT_EQ(open_bag_recording(dir / "be2.bag")->next()->depth.at(1, 1), 4001);

  b.big_endian = false;
  b.depth_units.reset();
  write_synthetic_bag(dir / "d.bag", b);
  src = open_bag_recording(dir / "d.bag");
  EXPECT_EQ(src->next()->depth.at(1, 1), 40008);  // assumed millimetres
  EXPECT_TRUE(any_contains(src->warnings(), "no depth units"));
}

TEST(BagRecording, IrAttachedToTheDepthFrameNearestInTime) {
  TempDir dir;
  SyntheticBag b;
  b.depth = {{2, 0, 10}, {2, 100000000, 20}, {2, 200000000, 30}, {2, 300000000, 40}};
  // Same stamp; 2 ms late; 60 ms late (beyond half the 100 ms interval); earlier than any.
  b.ir = {{2, 0, 11}, {2, 102000000, 21}, {2, 260000000, 31}, {1, 0, 41}};
  write_synthetic_bag(dir / "ir.bag", b);
  const auto frames = read_all(*open_bag_recording(dir / "ir.bag"));
  ASSERT_EQ(frames.size(), 4u);
  ASSERT_TRUE(frames[0].ir);
  ASSERT_TRUE(frames[1].ir);
  EXPECT_FALSE(frames[2].ir);  // nearest IR (2.26 s) is 60 ms away
  ASSERT_TRUE(frames[3].ir);   // 2.26 s is 40 ms from 2.3 s
  EXPECT_EQ(frames[0].ir->bits, 8);
  EXPECT_EQ(frames[0].ir->width, 8);
  for (int v = 0; v < 6; ++v)
    for (int u = 0; u < 8; ++u) {
      EXPECT_EQ(frames[0].ir->values[v * 8 + u], b.ir[0].value(u, v) & 0xff);
      EXPECT_EQ(frames[1].ir->values[v * 8 + u], b.ir[1].value(u, v) & 0xff);
      EXPECT_EQ(frames[3].ir->values[v * 8 + u], b.ir[2].value(u, v) & 0xff);
    }
  RecordingOptions no_ir;
  no_ir.load_ir = false;
  EXPECT_FALSE(open_bag_recording(dir / "ir.bag", no_ir)->next()->ir);
}

TEST(BagRecording, TopicsFoundByPatternWhateverTheDeviceAndSensor) {
  TempDir dir;
  SyntheticBag b;
  b.sensor = "/device_1/sensor_12";
  b.depth = {{3, 0, 50}, {3, 33000000, 60}};
  b.ir = b.depth;
  b.depth_units = 0.0001f;  // read from this sensor's option topic: raw 10·k + 3 → k mm
  b.depth[0].base = 10 * 50 + 3 - 7;
  write_synthetic_bag(dir / "d1.bag", b);
  auto src = open_bag_recording(dir / "d1.bag");
  const auto frames = read_all(*src);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].depth.at(0, 1), 50);  // raw 503
  EXPECT_TRUE(frames[1].ir);
  EXPECT_TRUE(src->warnings().empty());
}

TEST(BagRecording, DistortionInOpenCvOrderOrRefused) {
  TempDir dir;
  SyntheticBag b;
  b.depth = {{1, 0, 5}};
  b.distortion = {0.1, -0.02, 0.001, -0.002, 0.003};
  write_synthetic_bag(dir / "bc.bag", b);
  const auto d = open_bag_recording(dir / "bc.bag")->cameras()[0].intrinsics.distortion;
  ASSERT_TRUE(d);
  EXPECT_EQ(*d, b.distortion);

  b.distortion_model = "plumb_bob";
  write_synthetic_bag(dir / "pb.bag", b);
  EXPECT_EQ(*open_bag_recording(dir / "pb.bag")->cameras()[0].intrinsics.distortion, b.distortion);

  b.distortion_model = "Inverse Brown Conrady";
  write_synthetic_bag(dir / "ibc.bag", b);
  expect_error([&] { open_bag_recording(dir / "ibc.bag"); },
               {dir / "ibc.bag", "Inverse Brown Conrady", "tangential"});

  b.distortion = {0, 0, 0, 0, 0};
  write_synthetic_bag(dir / "ibc0.bag", b);
  EXPECT_FALSE(open_bag_recording(dir / "ibc0.bag")->cameras()[0].intrinsics.distortion);

  b.distortion_model = "Kannala Brandt4";
  b.distortion = {0.1, 0.2, 0.3, 0.4, 0};
  write_synthetic_bag(dir / "kb.bag", b);
  expect_error([&] { open_bag_recording(dir / "kb.bag"); }, {"Kannala Brandt4"});
}

// A synthetic bag of a chunk per frame, cut in its third frame's chunk.
TEST(BagRecording, CutShortSyntheticKeepsEarlierChunks) {
  TempDir dir;
  SyntheticBag b = five_frames();
  b.depth.erase(b.depth.begin() + 3);  // stamps 1.0, 1.2, 1.1, 1.3
  b.chunk_threshold = 1;
  write_synthetic_bag(dir / "whole.bag", b);
  const std::string bytes = test::read_text(dir / "whole.bag");
  // The frames kept grow with the length kept; find the longest cut that
  // keeps 2 (one byte short of the third frame's chunk's end).
  const auto kept = [&](size_t cut) -> int64_t {
    test::write_text(dir / "cut.bag", bytes.substr(0, cut));
    try {
      return open_bag_recording(dir / "cut.bag")->size_hint();
    } catch (const Error&) {
      return 0;
    }
  };
  size_t lo = 0, hi = bytes.size();  // kept(lo) < 3 <= kept(hi)
  while (hi - lo > 1) (kept((lo + hi) / 2) < 3 ? lo : hi) = (lo + hi) / 2;
  ASSERT_EQ(kept(lo), 2);
  auto src = open_bag_recording(dir / "cut.bag");
  const auto frames = read_all(*src);
  ASSERT_EQ(frames.size(), 2u);
  expect_synthetic(frames[0], b.depth[0], 8, 6);
  expect_synthetic(frames[1], b.depth[1], 8, 6);
  EXPECT_TRUE(any_contains(src->warnings(), "2 depth frames, the last at 1.200000 s"));
}

TEST(BagRecording, BadInputIsAnErrorNamingTheFileAndWhat) {
  TempDir dir;
  expect_error([&] { open_bag_recording(dir / "absent.bag"); },
               {dir / "absent.bag", "cannot open"});
  test::write_text(dir / "text.bag", "hello, not a bag\n");
  expect_error([&] { open_bag_recording(dir / "text.bag"); }, {dir / "text.bag", "not a ROS bag"});
  test::write_text(dir / "empty.bag", "");
  expect_error([&] { open_bag_recording(dir / "empty.bag"); }, {"not a ROS bag"});

  SyntheticBag colour;
  colour.with_depth = false;
  colour.depth = {{1, 0, 5}};
  write_synthetic_bag(dir / "colour.bag", colour);
  expect_error([&] { open_bag_recording(dir / "colour.bag"); },
               {dir / "colour.bag", "no depth stream", "/device_0/sensor_1/Color_0/image/data",
                "/device_0/sensor_1/Color_0/info/camera_info"});

  SyntheticBag no_info = five_frames();
  no_info.with_camera_info = false;
  write_synthetic_bag(dir / "noinfo.bag", no_info);
  expect_error(
      [&] { open_bag_recording(dir / "noinfo.bag"); },
      {dir / "noinfo.bag", "no camera_info", "/device_0/sensor_0/Depth_0/info/camera_info"});

  SyntheticBag enc = five_frames();
  enc.depth_encoding = "32FC1";
  write_synthetic_bag(dir / "enc.bag", enc);
  expect_error([&] { open_bag_recording(dir / "enc.bag"); },
               {dir / "enc.bag", "\"32FC1\"", "depth message 0"});

  SyntheticBag size = five_frames();
  size.info_width = 640;
  size.info_height = 480;
  write_synthetic_bag(dir / "size.bag", size);
  expect_error([&] { open_bag_recording(dir / "size.bag"); },
               {dir / "size.bag", "depth message 0 of 5", "1.000000 s", "8×6", "640×480"});
}

// A session through tests/io/session_to_bag.h (the session_to_bag tool's
// conversion) and back through the bag reader: two unsynchronised cameras,
// times off the millisecond grid and far from 0, Brown-Conrady and rational
// distortion, 8- and 16-bit IR (on some frames only), read back as the
// session reads, frame for frame, to the bit.
TEST(BagRecording, SessionRoundTripThroughBagsGivesTheSessionBack) {
  TempDir dir;
  const std::string session = dir / "session";
  Intrinsics in0{
      20, 12, 250.125, 251.5, 9.75, 5.25, std::vector<double>{0.1, -0.02, 0.001, -0.002, 0.003}};
  Intrinsics in1{20,
                 12,
                 300.5,
                 299.75,
                 10.25,
                 6.5,
                 std::vector<double>{0.5, -0.1, 0.001, 0.002, 0.01, 0.4, -0.05, 0.02}};
  {
    SessionWriter w(session, {"cam0", "cam1"}, {in0, in1});
    for (int k = 0; k < 6; ++k) {
      const double t0 = 0.016105541 + 0.033333337 * k, t1 = 1234.567890123 + 0.0661 * k;
      DepthImage d0{20, 12, std::vector<uint16_t>(240)}, d1 = d0;
      GreyImage ir0{20, 12, 8, std::vector<uint16_t>(240)},
          ir1{20, 12, 16, std::vector<uint16_t>(240)};
      for (int i = 0; i < 240; ++i) {
        d0.mm[i] = i % 7 == 0 ? 0 : static_cast<uint16_t>(900 + 37 * i + k);
        d1.mm[i] = static_cast<uint16_t>(60000 - 211 * i - k);
        ir0.values[i] = static_cast<uint16_t>((i * 13 + k) & 0xff);
        ir1.values[i] = static_cast<uint16_t>(40000 + 101 * i + k);
      }
      w.add_depth(0, k, t0, d0);
      w.add_depth(1, k, t1, d1);
      w.add_ir(0, k, t0, ir0);
      if (k != 2) w.add_ir(1, k, t1, ir1);
    }
    w.finish();
  }
  const Session s = open_session(session);
  RecordingSessionOptions o;
  std::vector<std::string> bags;
  for (const SessionCamera& c : s.cameras) {
    const test::SessionBag r = test::session_to_bag(session, c.name, dir / (c.name + ".bag"));
    EXPECT_EQ(r.frames, 6);
    EXPECT_EQ(r.ir_frames, c.name == "cam0" ? 6 : 5);
    EXPECT_EQ(r.first_t_s, c.depth.front().t_s);
    bags.push_back(dir / (c.name + ".bag"));
    o.camera_names.push_back(c.name);
    o.offsets_s[c.name] = r.first_t_s;
  }

  // Each bag alone: the camera's intrinsics, and no warning.
  for (size_t c = 0; c < bags.size(); ++c) {
    auto one = open_bag_recording(bags[c]);
    const Intrinsics &a = s.cameras[c].intrinsics, &b = one->cameras()[0].intrinsics;
    EXPECT_EQ(b.width, a.width);
    EXPECT_EQ(b.height, a.height);
    EXPECT_EQ(b.fx, a.fx);
    EXPECT_EQ(b.fy, a.fy);
    EXPECT_EQ(b.cx, a.cx);
    EXPECT_EQ(b.cy, a.cy);
    EXPECT_EQ(b.distortion, a.distortion);
    EXPECT_EQ(one->size_hint(), 6);
    EXPECT_TRUE(one->warnings().empty());
  }

  // Both, as `process cam0.bag cam1.bag --offset …` reads them, against the session.
  auto from_bags = open_recordings(bags, o);
  auto from_session = open_session_source(s);
  ASSERT_EQ(from_bags->cameras().size(), 2u);
  EXPECT_EQ(from_bags->cameras()[1].name, "cam1");
  int n = 0;
  while (auto want = from_session->next()) {
    SCOPED_TRACE("frame " + std::to_string(n++));
    auto got = from_bags->next();
    ASSERT_TRUE(got);
    EXPECT_EQ(got->camera, want->camera);
    EXPECT_EQ(got->index, want->index);
    EXPECT_EQ(got->t_s, want->t_s);  // the index's time, to the bit
    EXPECT_EQ(got->t_s, s.cameras[want->camera].depth[want->index].t_s);
    EXPECT_EQ(got->depth.width, want->depth.width);
    EXPECT_EQ(got->depth.mm, want->depth.mm);
    ASSERT_EQ(got->ir.has_value(), want->ir.has_value());
    if (want->ir) {
      EXPECT_EQ(got->ir->bits, want->ir->bits);
      EXPECT_EQ(got->ir->values, want->ir->values);
    }
  }
  EXPECT_EQ(n, 12);
  EXPECT_FALSE(from_bags->next());
  EXPECT_TRUE(from_bags->warnings().empty());

  // Errors name the session, the index line; no bag is left behind.
  expect_error([&] { test::session_to_bag(session, "cam7", dir / "x.bag"); },
               {session, "no camera \"cam7\"", "cam0, cam1"});
  test::write_text(session + "/cam0/depth.txt",
                   "# depth frames of cam0\n0.1 depth/000000.png\n0.2000000004 depth/000001.png\n");
  expect_error([&] { test::session_to_bag(session, "cam0", dir / "x.bag"); },
               {"cam0/depth.txt:3", "0.2000000004", "not on the nanosecond grid", "0.200000000 s"});
  EXPECT_FALSE(fs::exists(dir / "x.bag"));
}

}  // namespace
}  // namespace breathcam
