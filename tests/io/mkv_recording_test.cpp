#include "io/mkv_recording.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/k4a_calibration.h"
#include "io/mkv_test_writer.h"
#include "io/mkv_writer.h"
#include "test_util.h"

namespace breathcam {
namespace {

namespace fs = std::filesystem;
using namespace test;

// ../shared/fixtures (fixtures/README.md): an Azure Kinect recording that a
// real device wrote (pyk4a's tests/assets, MIT), with its calibration.
const fs::path kFixtures = BREATHCAM_FIXTURES_DIR;
const fs::path kMkv = kFixtures / "azure-kinect" / "recording.mkv";
const fs::path kCalibration = kFixtures / "azure-kinect" / "calibration.json";

#define NEED_FIXTURE() \
  if (!fs::exists(kMkv)) GTEST_SKIP() << kMkv << " is absent"

std::vector<Frame> read_all(FrameSource& s) {
  std::vector<Frame> out;
  while (auto f = s.next()) out.push_back(std::move(*f));
  return out;
}

// Figures from independent tools on the fixture:
//   ffprobe -v error -select_streams 1 -show_entries packet=pts_time,size -of compact recording.mkv
//     → one depth block, pts 0.463945 s, 737280 bytes; K4A_START_OFFSET_NS 336277000
//   ffmpeg -i recording.mkv -map 0:1 -fps_mode passthrough -f rawvideo -pix_fmt gray16le d.raw
//     → depth (320, 288) 1939, (333, 349) 1883, (0, 0) 0; 281945 pixels non-zero, max 3690
//   the same for -map 0:2 (IR): (320, 288) 399, (333, 349) 361
TEST(MkvRecording, ReadsTheAzureKinectFixture) {
  NEED_FIXTURE();
  auto src = open_mkv_recording(kMkv.string());
  ASSERT_EQ(src->cameras().size(), 1u);
  EXPECT_EQ(src->cameras()[0].name, "recording");
  const std::vector<Frame> frames = read_all(*src);
  ASSERT_EQ(frames.size(), 1u);
  const Frame& f = frames[0];
  EXPECT_EQ(f.index, 0);
  EXPECT_NEAR(f.t_s, 0.463945 + 0.336277, 1e-9);
  ASSERT_EQ(f.depth.width, 640);
  ASSERT_EQ(f.depth.height, 576);
  EXPECT_EQ(f.depth.at(320, 288), 1939);
  EXPECT_EQ(f.depth.at(333, 349), 1883);
  EXPECT_EQ(f.depth.at(0, 0), 0);
  int nonzero = 0, max = 0;
  for (uint16_t v : f.depth.mm) nonzero += v > 0, max = std::max<int>(max, v);
  EXPECT_EQ(nonzero, 281945);
  EXPECT_EQ(max, 3690);
  ASSERT_TRUE(f.ir.has_value());
  EXPECT_EQ(f.ir->bits, 16);
  EXPECT_EQ(f.ir->values[288 * 640 + 320], 399);
  EXPECT_EQ(f.ir->values[349 * 640 + 333], 361);
  EXPECT_TRUE(src->warnings().empty());
  // Without IR when asked.
  RecordingOptions o;
  o.load_ir = false;
  o.camera_name = "bed-left";
  auto no_ir = open_mkv_recording(kMkv.string(), o);
  EXPECT_EQ(no_ir->cameras()[0].name, "bed-left");
  EXPECT_FALSE(no_ir->next()->ir.has_value());
}

// Every pixel against FFmpeg's own decoder, where the ffmpeg program is installed.
TEST(MkvRecording, DepthMatchesFfmpegEveryPixel) {
  NEED_FIXTURE();
  if (std::system("ffmpeg -version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no ffmpeg";
  TempDir dir;
  const fs::path raw = dir / "d.raw";
  const std::string cmd = "ffmpeg -v error -y -i '" + kMkv.string() +
                          "' -map 0:1 -fps_mode passthrough -f rawvideo -pix_fmt gray16le '" +
                          raw.string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string bytes = read_text(raw);
  auto src = open_mkv_recording(kMkv.string());
  const Frame f = *src->next();
  ASSERT_EQ(bytes.size(), 2 * f.depth.mm.size());
  size_t differ = 0;
  for (size_t i = 0; i < f.depth.mm.size(); ++i) {
    const uint16_t v = static_cast<uint8_t>(bytes[2 * i]) | static_cast<uint8_t>(bytes[2 * i + 1])
                                                                << 8;
    differ += v != f.depth.mm[i];
  }
  EXPECT_EQ(differ, 0u);
}

// The intrinsics are the calibration file's own numbers, converted as the SDK
// does for NFOV_UNBINNED (1024² sensor, crop 192, 180, centres −0.5).
TEST(MkvRecording, IntrinsicsAreTheCalibrationsNumbers) {
  NEED_FIXTURE();
  auto src = open_mkv_recording(kMkv.string());
  const Intrinsics& K = src->cameras()[0].intrinsics;
  // calibration.json, CALIBRATION_CameraLocationD0, ModelParameters:
  // cx, cy, fx, fy, k1…k6, codx, cody, p2, p1.
  EXPECT_EQ(K.width, 640);
  EXPECT_EQ(K.height, 576);
  EXPECT_NEAR(K.fx, 0.4927808940410614 * 1024, 1e-9);
  EXPECT_NEAR(K.fy, 0.49290284514427185 * 1024, 1e-9);
  EXPECT_NEAR(K.cx, 0.5129697918891907 * 1024 - 192 - 0.5, 1e-9);
  EXPECT_NEAR(K.cy, 0.5169235467910767 * 1024 - 180 - 0.5, 1e-9);
  ASSERT_TRUE(K.distortion.has_value());
  const std::vector<double> want{
      0.5479397773742676,    -0.020971370860934258, 2.0557534298859537e-05, -7.210415787994862e-05,
      -0.002652231603860855, 0.8896790742874146,    0.08613020926713943,    -0.013910384848713875};
  ASSERT_EQ(K.distortion->size(), 8u);
  for (size_t i = 0; i < 8; ++i) EXPECT_DOUBLE_EQ((*K.distortion)[i], want[i]) << i;
  // The attachment is the same calibration the SDK exported beside it.
  const Intrinsics E =
      k4a_depth_intrinsics(read_text(kCalibration.string()), "NFOV_UNBINNED", "c.json");
  EXPECT_DOUBLE_EQ(E.fx, K.fx);
  EXPECT_DOUBLE_EQ(E.cy, K.cy);
}

TEST(K4aCalibration, EveryDepthModeAndBadCalibrations) {
  if (!fs::exists(kCalibration)) GTEST_SKIP() << kCalibration << " is absent";
  const std::string text = read_text(kCalibration.string());
  const double cx = 0.5129697918891907, fx = 0.4927808940410614;
  struct Mode {
    const char* name;
    int w, h, binned, crop_x;
  };
  for (const Mode m :
       {Mode{"NFOV_2X2BINNED", 320, 288, 512, 96}, Mode{"WFOV_UNBINNED", 1024, 1024, 1024, 0},
        Mode{"WFOV_2X2BINNED", 512, 512, 512, 0}, Mode{"PASSIVE_IR", 1024, 1024, 1024, 0}}) {
    const Intrinsics K = k4a_depth_intrinsics(text, m.name, "c.json");
    EXPECT_EQ(K.width, m.w) << m.name;
    EXPECT_EQ(K.height, m.h) << m.name;
    EXPECT_NEAR(K.fx, fx * m.binned, 1e-9) << m.name;
    EXPECT_NEAR(K.cx, cx * m.binned - m.crop_x - 0.5, 1e-9) << m.name;
  }
  expect_error([&] { k4a_depth_intrinsics(text, "OFF", "c.json"); }, {"c.json", "OFF"});
  expect_error([&] { k4a_depth_intrinsics("{not json", "NFOV_UNBINNED", "c.json"); },
               {"c.json", "not valid JSON"});
  expect_error([&] { k4a_depth_intrinsics(R"({"a": 1e400})", "NFOV_UNBINNED", "c.json"); },
               {"c.json", "not valid JSON"});
  expect_error([&] { k4a_depth_intrinsics("{}", "NFOV_UNBINNED", "c.json"); },
               {"c.json", "CalibrationInformation"});
  expect_error(
      [&] {
        k4a_depth_intrinsics(R"({"CalibrationInformation": {"Cameras": []}})", "NFOV_UNBINNED",
                             "c.json");
      },
      {"c.json", "no depth camera"});
  expect_error(
      [&] {
        k4a_depth_intrinsics(
            R"({"CalibrationInformation": {"Cameras": [{"Location": "CALIBRATION_CameraLocationD0",
              "SensorWidth": 1024, "SensorHeight": 1024, "Intrinsics": {"ModelType":
              "CALIBRATION_LensDistortionModelBrownConrady", "ModelParameters": [0.5, 0.5]}}]}})",
            "NFOV_UNBINNED", "c.json");
      },
      {"c.json", "14 numbers"});
}

std::vector<uint16_t> ramp(int w, int h, int base) {
  std::vector<uint16_t> v(static_cast<size_t>(w) * h);
  for (size_t i = 0; i < v.size(); ++i) v[i] = static_cast<uint16_t>(base + i % 4000);
  return v;
}

// Files made on purpose in the recorder's layout: several frames with IR,
// a repeated timestamp, and the errors a user can meet.
TEST(MkvRecording, WrittenFilesAndBadInput) {
  if (!fs::exists(kCalibration)) GTEST_SKIP() << kCalibration << " is absent";
  const std::string calib = read_text(kCalibration.string());
  TempDir dir;
  const std::vector<MkvTrack> depth_ir{{"DEPTH"}, {"IR"}};
  std::vector<test::MkvPacket> packets;
  for (int k = 0; k < 4; ++k) {
    packets.push_back({0, 200000 * k, ramp(640, 576, 500 + k)});
    packets.push_back({1, 200000 * k, ramp(640, 576, 50 + k)});
  }
  packets.push_back({0, 600000, ramp(640, 576, 900)});  // the same time again
  const fs::path good = dir / "cam3.mkv";
  test::write_test_mkv(good.string(), depth_ir, packets, calib, 1000000000);
  {
    auto src = open_mkv_recording(good.string());
    EXPECT_EQ(src->cameras()[0].name, "cam3");
    const auto frames = read_all(*src);
    ASSERT_EQ(frames.size(), 4u);
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(frames[k].index, k);
      EXPECT_NEAR(frames[k].t_s, 1.0 + 0.2 * k, 1e-9);
      EXPECT_EQ(frames[k].depth.mm[7], 500 + k + 7);
      ASSERT_TRUE(frames[k].ir.has_value()) << k;
      EXPECT_EQ(frames[k].ir->values[7], 50 + k + 7);
    }
    ASSERT_EQ(src->warnings().size(), 1u);
    EXPECT_NE(src->warnings()[0].find("not after"), std::string::npos) << src->warnings()[0];
  }
  // Cut short: the complete frames before the cut, and a warning; cut in the
  // header: an error naming the file.
  const std::string bytes = read_text(good);
  for (double share : {0.55, 0.8, 0.97}) {
    const fs::path cut = dir / "cut.mkv";
    std::ofstream(cut, std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size() * share));
    auto src = open_mkv_recording(cut.string());
    const auto frames = read_all(*src);
    EXPECT_GE(frames.size(), 1u) << share;
    EXPECT_LE(frames.size(), 4u) << share;
    for (const Frame& f : frames) EXPECT_EQ(f.depth.mm.size(), 640u * 576u);
    ASSERT_FALSE(src->warnings().empty()) << share;
    EXPECT_NE(src->warnings().back().find("cut.mkv"), std::string::npos);
    EXPECT_NE(src->warnings().back().find("cut short"), std::string::npos)
        << src->warnings().back();
  }
  {
    const fs::path cut = dir / "head.mkv";
    std::ofstream(cut, std::ios::binary).write(bytes.data(), 40);
    expect_error([&] { open_mkv_recording(cut.string()); }, {"head.mkv"});
  }
  expect_error([&] { open_mkv_recording(dir / "none.mkv"); }, {"none.mkv"});
  write_text(dir / "text.mkv", "not a recording\n");
  expect_error([&] { open_mkv_recording(dir / "text.mkv"); }, {"text.mkv"});
  // A colour-only recording.
  const fs::path colour = dir / "colour.mkv";
  test::write_test_mkv(colour.string(), {{"COLOR"}}, {{0, 0, ramp(640, 576, 0)}}, calib);
  expect_error([&] { open_mkv_recording(colour.string()); },
               {"colour.mkv", "no DEPTH track", "COLOR"});
  // Depth in another format.
  const fs::path y16 = dir / "y16.mkv";
  MkvTrack other{"DEPTH"};
  other.tag = MKTAG('Y', '1', '6', ' ');
  test::write_test_mkv(y16.string(), {other}, {{0, 0, ramp(640, 576, 0)}}, calib);
  expect_error([&] { open_mkv_recording(y16.string()); }, {"y16.mkv", "DEPTH", "b16g"});
  // No calibration, a calibration that does not parse.
  const fs::path nocal = dir / "nocal.mkv";
  test::write_test_mkv(nocal.string(), {{"DEPTH"}}, {{0, 0, ramp(640, 576, 0)}}, "");
  expect_error([&] { open_mkv_recording(nocal.string()); }, {"nocal.mkv", "calibration.json"});
  const fs::path badcal = dir / "badcal.mkv";
  test::write_test_mkv(badcal.string(), {{"DEPTH"}}, {{0, 0, ramp(640, 576, 0)}}, "{oops");
  expect_error([&] { open_mkv_recording(badcal.string()); },
               {"badcal.mkv", "calibration.json", "not valid JSON"});
  // A depth mode whose size is not the track's.
  const fs::path wrong = dir / "wrong.mkv";
  MkvTrack binned{"DEPTH"};
  binned.depth_mode = "NFOV_2X2BINNED";
  test::write_test_mkv(wrong.string(), {binned}, {{0, 0, ramp(640, 576, 0)}}, calib);
  expect_error([&] { open_mkv_recording(wrong.string()); }, {"wrong.mkv", "640×576", "320×288"});
}

}  // namespace
}  // namespace breathcam

namespace breathcam {
namespace {

// The writer's file read back: the same frames, times to the millisecond
// (FFmpeg's Matroska muxer keeps whole milliseconds), and the intrinsics
// through the device's own calibration form.
TEST(MkvWriter, RoundTripThroughTheRecordersLayout) {
  TempDir dir;
  Intrinsics K;
  K.width = 640;
  K.height = 576;
  K.fx = 504.25;
  K.fy = 504.5;
  K.cx = 321.75;
  K.cy = 330.125;
  K.distortion = std::vector<double>{0.5, -0.02, 2e-5, -7e-5, -0.0026, 0.89, 0.086, -0.014};
  const std::string path = dir / "cam7.mkv";
  std::vector<Frame> in;
  {
    MkvWriter w(path, K, true, 12.5);
    for (int k = 0; k < 3; ++k) {
      Frame f;
      f.index = k;
      f.t_s = 12.5 + 0.033 * k;
      f.depth.width = 640;
      f.depth.height = 576;
      f.depth.mm = ramp(640, 576, 600 + 10 * k);
      GreyImage g;
      g.width = 640;
      g.height = 576;
      g.bits = 16;
      g.values = ramp(640, 576, 40 + k);
      f.ir = g;
      w.add(f);
      in.push_back(f);
    }
    w.finish();
  }
  auto src = open_mkv_recording(path);
  const Intrinsics& R = src->cameras()[0].intrinsics;
  EXPECT_NEAR(R.fx, K.fx, 1e-12);
  EXPECT_NEAR(R.fy, K.fy, 1e-12);
  EXPECT_NEAR(R.cx, K.cx, 1e-12);
  EXPECT_NEAR(R.cy, K.cy, 1e-12);
  ASSERT_TRUE(R.distortion.has_value());
  for (size_t i = 0; i < 8; ++i) EXPECT_DOUBLE_EQ((*R.distortion)[i], (*K.distortion)[i]) << i;
  const auto out = read_all(*src);
  ASSERT_EQ(out.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(out[k].t_s, in[k].t_s, 1e-9) << k;
    EXPECT_EQ(out[k].depth.mm, in[k].depth.mm) << k;
    ASSERT_TRUE(out[k].ir.has_value());
    EXPECT_EQ(out[k].ir->values, in[k].ir->values) << k;
  }
  EXPECT_TRUE(src->warnings().empty());
  // Sizes and models the device's format cannot hold.
  Intrinsics kinect2 = K;
  kinect2.width = 512;
  kinect2.height = 424;
  expect_error([&] { MkvWriter(dir / "k2.mkv", kinect2, false, 0); }, {"k2.mkv", "512×424"});
  Intrinsics prism = K;
  prism.distortion = std::vector<double>(12, 0.01);
  expect_error([&] { MkvWriter(dir / "p.mkv", prism, false, 0); }, {"12 distortion coefficients"});
}

}  // namespace
}  // namespace breathcam
