#include "io/frame_index.h"

#include "test_util.h"

namespace breathcam {
namespace {

using test::expect_error;
using test::TempDir;
using test::write_text;

TEST(FrameIndex, ReadsEntriesAndSkipsComments) {
  TempDir dir;
  write_text(
      dir / "depth.txt",
      "# comment\n\n0.033 depth/000000.png\n0.066\tdepth/000001.png\r\n  # indented comment\n");
  const auto e = read_frame_index(dir / "depth.txt");
  ASSERT_EQ(e.size(), 2u);
  EXPECT_DOUBLE_EQ(e[0].t_s, 0.033);
  EXPECT_EQ(e[0].path, "depth/000000.png");
  EXPECT_EQ(e[0].line, 3);
  EXPECT_EQ(e[1].path, "depth/000001.png");
}

TEST(FrameIndex, RoundTrip) {
  TempDir dir;
  std::vector<IndexEntry> in{{0.000123, "depth/000000.png", 0}, {1.5, "depth/000001.png", 0}};
  write_frame_index(dir / "d.txt", in, "test");
  const auto out = read_frame_index(dir / "d.txt");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].t_s, in[0].t_s, 1e-9);
  EXPECT_EQ(out[1].path, in[1].path);
}

TEST(FrameIndex, NonIncreasingTimestampNamesLine) {
  TempDir dir;
  write_text(dir / "depth.txt", "1.0 a.png\n2.0 b.png\n2.0 c.png\n");
  expect_error([&] { read_frame_index(dir / "depth.txt"); },
               {"depth.txt:3", "strictly increase", "line 2"});
}

TEST(FrameIndex, MalformedLineNamesLine) {
  TempDir dir;
  write_text(dir / "depth.txt", "1.0 a.png\nnot-a-number b.png\n");
  expect_error([&] { read_frame_index(dir / "depth.txt"); }, {"depth.txt:2", "not a number"});
  write_text(dir / "depth.txt", "1.0\n");
  expect_error([&] { read_frame_index(dir / "depth.txt"); }, {"depth.txt:1", "TIMESTAMP PATH"});
}

TEST(FrameIndex, MissingFile) {
  TempDir dir;
  expect_error([&] { read_frame_index(dir / "nope.txt"); }, {"nope.txt", "cannot open"});
}

}  // namespace
}  // namespace breathcam
