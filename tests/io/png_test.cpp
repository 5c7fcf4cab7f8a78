#include "io/png.h"

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "test_util.h"

namespace breathcam {
namespace {

using test::expect_error;
using test::TempDir;

DepthImage ramp(int w, int h) {
  DepthImage d;
  d.width = w;
  d.height = h;
  for (int i = 0; i < w * h; ++i) d.mm.push_back(static_cast<uint16_t>((i * 37) % 65536));
  return d;
}

TEST(Png, DepthRoundTripIsExact) {
  TempDir dir;
  const DepthImage d = ramp(64, 48);
  write_depth_png(dir / "d.png", d);
  const DepthImage r = read_depth_png(dir / "d.png", 64, 48);
  EXPECT_EQ(r.width, 64);
  EXPECT_EQ(r.height, 48);
  EXPECT_EQ(r.mm, d.mm);
}

TEST(Png, GreyRoundTrip8And16Bit) {
  TempDir dir;
  for (int bits : {8, 16}) {
    GreyImage g;
    g.width = 10;
    g.height = 7;
    g.bits = bits;
    for (int i = 0; i < 70; ++i)
      g.values.push_back(static_cast<uint16_t>(bits == 8 ? i * 3 : i * 900));
    write_grey_png(dir / "g.png", g);
    const GreyImage r = read_grey_png(dir / "g.png");
    EXPECT_EQ(r.bits, bits);
    EXPECT_EQ(r.values, g.values);
  }
}

TEST(Png, MissingFile) {
  TempDir dir;
  expect_error([&] { read_depth_png(dir / "cam0/depth/000042.png"); },
               {"000042.png", "cannot open"});
}

TEST(Png, UnreadableFile) {
  TempDir dir;
  test::write_text(dir / "bad.png", "this is not an image at all");
  expect_error([&] { read_depth_png(dir / "bad.png"); }, {"bad.png", "not a PNG"});
}

TEST(Png, TruncatedFile) {
  TempDir dir;
  write_depth_png(dir / "d.png", ramp(64, 48));
  const auto size = std::filesystem::file_size(dir / "d.png");
  std::filesystem::resize_file(dir / "d.png", size / 2);
  expect_error([&] { read_depth_png(dir / "d.png"); }, {"d.png", "truncated"});
}

TEST(Png, CorruptDataWithIntactEnd) {
  TempDir dir;
  write_depth_png(dir / "d.png", ramp(64, 48));
  std::fstream f(dir / "d.png", std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(60);
  const std::string junk(200, '\x5a');
  f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  f.close();
  expect_error([&] { read_depth_png(dir / "d.png"); }, {"d.png", "corrupt"});
}

TEST(Png, WrongSize) {
  TempDir dir;
  write_depth_png(dir / "d.png", ramp(640, 480));
  expect_error([&] { read_depth_png(dir / "d.png", 512, 424); },
               {"d.png", "expected 512×424, got 640×480"});
}

TEST(Png, EightBitDepthIsRejected) {
  TempDir dir;
  cv::Mat m(48, 64, CV_8UC1, cv::Scalar(100));
  cv::imwrite(dir / "d8.png", m);
  expect_error([&] { read_depth_png(dir / "d8.png"); },
               {"d8.png", "16-bit single-channel", "got 8-bit 1-channel"});
  cv::Mat c(48, 64, CV_16UC3, cv::Scalar(100, 100, 100));
  cv::imwrite(dir / "d3.png", c);
  expect_error([&] { read_depth_png(dir / "d3.png"); }, {"d3.png", "got 16-bit 3-channel"});
}

}  // namespace
}  // namespace breathcam
