#include "io/recording_session.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/mkv_test_writer.h"
#include "test_util.h"

namespace breathcam {
namespace {

using namespace test;
namespace fs = std::filesystem;

const fs::path kCalibration =
    fs::path(BREATHCAM_FIXTURES_DIR) / "azure-kinect" / "calibration.json";

// Two devices whose clocks share nothing (first frames at 5.0 s and 100.02 s
// of their own time), at 5 and 10 fps: aligned by their first frames, merged
// in time order, one camera offset by hand.
TEST(RecordingSession, AlignsByStartAndMergesInTimeOrder) {
  if (!fs::exists(kCalibration)) GTEST_SKIP() << kCalibration << " is absent";
  const std::string calib = read_text(kCalibration.string());
  TempDir dir;
  auto frames = [](int n, int64_t step_us, uint16_t value) {
    std::vector<MkvPacket> p;
    for (int k = 0; k < n; ++k)
      p.push_back({0, k * step_us, std::vector<uint16_t>(640 * 576, value)});
    return p;
  };
  const fs::path a = dir / "a.mkv", b = dir / "b.mkv";
  write_test_mkv(a.string(), {{"DEPTH"}}, frames(3, 200000, 1000), calib, 5000000000);
  write_test_mkv(b.string(), {{"DEPTH"}}, frames(5, 100000, 2000), calib, 100020000000);
  {
    auto s = open_recordings({a.string(), b.string()});
    ASSERT_EQ(s->cameras().size(), 2u);
    EXPECT_EQ(s->cameras()[0].name, "a");
    EXPECT_EQ(s->cameras()[1].name, "b");
    std::vector<std::pair<int, double>> got;
    while (auto f = s->next()) {
      EXPECT_EQ(f->depth.mm[0], f->camera == 0 ? 1000 : 2000);
      got.push_back({f->camera, f->t_s});
    }
    // a at 0, 0.2, 0.4; b at 0, 0.1, …, 0.4; ties: the lower camera first.
    const std::vector<std::pair<int, double>> want{{0, 0.0}, {1, 0.0}, {1, 0.1}, {0, 0.2},
                                                   {1, 0.2}, {1, 0.3}, {0, 0.4}, {1, 0.4}};
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) {
      EXPECT_EQ(got[i].first, want[i].first) << i;
      EXPECT_NEAR(got[i].second, want[i].second, 1e-9) << i;
    }
  }
  RecordingSessionOptions o;
  o.camera_names = {"left", "right"};
  o.offsets_s = {{"right", 0.05}};
  auto s = open_recordings({a.string(), b.string()}, o);
  EXPECT_EQ(s->cameras()[1].name, "right");
  s->next();  // left at 0
  const auto f = s->next();
  EXPECT_EQ(f->camera, 1);
  EXPECT_NEAR(f->t_s, 0.05, 1e-9);
  o.camera_names = {"left"};
  expect_error([&] { open_recordings({a.string(), b.string()}, o); }, {"2 recordings", "1 camera"});
  expect_error([&] { open_recordings({a.string(), a.string()}); }, {"a.mkv", "like another"});
  o = {};
  o.offsets_s = {{"c", 1}};
  expect_error([&] { open_recordings({a.string()}, o); }, {"--offset c", "no recording"});
  expect_error([&] { open_recordings({dir / "x.avi"}); }, {"x.avi", "not a recording"});
  // Tracks but no depth frame (only an IR one).
  write_test_mkv(dir / "empty.mkv", {{"DEPTH"}, {"IR"}},
                 {{1, 0, std::vector<uint16_t>(640 * 576, 7)}}, calib);
  expect_error([&] { open_recordings({dir / "empty.mkv"}); }, {"empty.mkv", "no depth frame"});
}

}  // namespace
}  // namespace breathcam
