#include "io/session_appender.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <random>

#include "io/png.h"
#include "io/session.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace breathcam {
namespace {

using test::expect_error;
using test::TempDir;

Intrinsics small_intrinsics() {
  Intrinsics k;
  k.width = 16, k.height = 12, k.fx = k.fy = 20, k.cx = 7.5, k.cy = 5.5;
  return k;
}

// A depth frame whose pixels all hold `mm`; noisy ones compress badly (large PNGs).
DepthImage frame(uint16_t mm, bool noisy = false, int w = 16, int h = 12) {
  DepthImage d;
  d.width = w, d.height = h;
  d.mm.assign(static_cast<size_t>(w) * h, mm);
  std::mt19937 rng(mm);
  if (noisy)
    for (auto& v : d.mm) v = static_cast<uint16_t>(rng());
  return d;
}

TEST(SessionAppender, SessionIsValidAfterEveryFrameWithoutAnyFinish) {
  TempDir tmp;
  const std::string dir = tmp / "s";
  auto a = SessionAppender::create(dir, {"cam0", "cam1"}, {small_intrinsics(), small_intrinsics()},
                                   {1, std::nullopt, "test"});
  EXPECT_TRUE(a->add_depth(0, 0.0, frame(1000)));
  EXPECT_TRUE(a->add_depth(1, 0.01, frame(1001)));
  EXPECT_TRUE(a->add_depth(0, 0.033, frame(1002)));
  // Read while the appender is still open: nothing is written at the end.
  const Session s = open_session(dir);
  ASSERT_EQ(s.cameras.size(), 2u);
  ASSERT_EQ(s.cameras[0].depth.size(), 2u);
  EXPECT_EQ(s.cameras[0].depth[1].path, "depth/000001.png");
  EXPECT_DOUBLE_EQ(s.cameras[0].depth[1].t_s, 0.033);
  EXPECT_EQ(s.notes, "test");
  EXPECT_EQ(read_depth_png(dir + "/cam0/depth/000001.png").mm[0], 1002);
  EXPECT_EQ(a->depth_frames(0), 2);
}

TEST(SessionAppender, RefusesTimesThatDoNotIncrease) {
  TempDir tmp;
  auto a = SessionAppender::create(tmp / "s", {"cam0"}, {small_intrinsics()});
  EXPECT_TRUE(a->add_depth(0, 1.0, frame(1)));
  EXPECT_FALSE(a->add_depth(0, 1.0, frame(2)));
  EXPECT_FALSE(a->add_depth(0, 0.5, frame(2)));
  EXPECT_FALSE(a->add_depth(0, 1.0 + 1e-12, frame(2)));  // the same in the index's 9 decimals
  EXPECT_TRUE(a->add_depth(0, 1.1, frame(3)));
  EXPECT_EQ(open_session(tmp / "s").cameras[0].depth.size(), 2u);
  EXPECT_EQ(a->depth_frames(0), 2);
}

TEST(SessionAppender, RefusesAFolderInUse) {
  TempDir tmp;
  test::write_text(tmp / "s/other.txt", "x");
  expect_error([&] { SessionAppender::create(tmp / "s", {"cam0"}, {small_intrinsics()}); },
               {"s", "not an empty folder", "--resume"});
}

TEST(SessionAppender, ResumeContinuesNumberingTimesAndNotes) {
  TempDir tmp;
  const std::string dir = tmp / "s";
  {
    auto a = SessionAppender::create(dir, {"cam0"}, {small_intrinsics()}, {1, std::nullopt, "one"});
    a->add_depth(0, 10.0, frame(1));
    a->add_depth(0, 10.1, frame(2));
    GreyImage ir;
    ir.width = 16, ir.height = 12, ir.bits = 8;
    ir.values.assign(16 * 12, 7);
    a->add_ir(0, 10.1, ir);
  }
  test::write_text(dir + "/cam0/depth/000002.png.tmp.999", "half a frame");  // a killed writer's
  auto b = SessionAppender::resume(dir, {"cam0"}, {small_intrinsics()}, {1, std::nullopt, "two"});
  EXPECT_EQ(b->depth_frames(0), 2);
  EXPECT_DOUBLE_EQ(*b->last_depth_time(0), 10.1);
  EXPECT_FALSE(b->add_depth(0, 10.05, frame(3)));  // before the first run's last frame
  EXPECT_TRUE(b->add_depth(0, 10.2, frame(4)));
  const Session s = open_session(dir);
  ASSERT_EQ(s.cameras[0].depth.size(), 3u);
  EXPECT_EQ(s.cameras[0].depth[2].path, "depth/000002.png");
  EXPECT_EQ(read_depth_png(dir + "/cam0/depth/000002.png").mm[0], 4);
  EXPECT_EQ(s.cameras[0].ir.size(), 1u);
  EXPECT_EQ(s.notes, "one; two");
  EXPECT_FALSE(fs::exists(dir + "/cam0/depth/000002.png.tmp.999"));
}

TEST(SessionAppender, ResumeOfASessionKilledBeforeItsFirstFrame) {
  TempDir tmp;
  const std::string dir = tmp / "s";
  SessionAppender::create(dir, {"cam0"}, {small_intrinsics()});
  auto b = SessionAppender::resume(dir, {"cam0"}, {small_intrinsics()});
  EXPECT_EQ(b->depth_frames(0), 0);
  EXPECT_TRUE(b->add_depth(0, 0.5, frame(5)));
  EXPECT_EQ(open_session(dir).cameras[0].depth[0].path, "depth/000000.png");
}

TEST(SessionAppender, ResumeRefusesOtherCameras) {
  TempDir tmp;
  const std::string dir = tmp / "s";
  SessionAppender::create(dir, {"cam0"}, {small_intrinsics()});
  expect_error([&] { SessionAppender::resume(dir, {"cam1"}, {small_intrinsics()}); },
               {"session.json", "cannot resume", "cam0", "cam1"});
  Intrinsics other = small_intrinsics();
  other.fx = 21;
  expect_error([&] { SessionAppender::resume(dir, {"cam0"}, {other}); },
               {"cam0/intrinsic.json", "intrinsics differ"});
  expect_error([&] { SessionAppender::resume(tmp / "none", {"cam0"}, {other}); },
               {"none", "not a session"});
}

// Disk full, as the kernel reports it: a file-size limit (RLIMIT_FSIZE) in a
// child process, with SIGXFSZ ignored so that the write fails (EFBIG)
// instead of killing the process. Small frames fill the index up to the
// limit; then a large one (noise compresses badly) fails as a PNG.
// Exit code: 10 + frames written when the expected error came, 1 otherwise.
int write_until_full(const std::string& dir, bool big_frame_after, int* frames_written) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{2048, 2048};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    int n = 0;
    try {
      auto a = SessionAppender::resume(dir, {"cam0"}, {small_intrinsics()});
      for (; n < 200; ++n) {
        if (big_frame_after && n == 5)
          a->add_depth(0, 100.0 + n, frame(9, true, 64, 64));  // ~8 KB: over the limit
        else
          a->add_depth(0, 100.0 + n, frame(static_cast<uint16_t>(n)));
      }
    } catch (const Error& e) {
      const std::string m = e.what();
      const bool named =
          m.find(big_frame_after ? "depth/000005.png" : "depth.txt") != std::string::npos &&
          m.find("File too large") != std::string::npos;
      ::_exit(named ? 10 + n : 1);
    }
    ::_exit(2);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status)) return -1;
  *frames_written = WEXITSTATUS(status) - 10;
  return WEXITSTATUS(status) >= 10 ? 0 : WEXITSTATUS(status);
}

TEST(SessionAppender, DiskFullLeavesAValidSessionUpToTheLastFrame) {
  for (bool big : {false, true}) {
    TempDir tmp;
    const std::string dir = tmp / "s";
    SessionAppender::create(dir, {"cam0"}, {small_intrinsics()});
    int written = -1;
    ASSERT_EQ(write_until_full(dir, big, &written), 0) << (big ? "big frame" : "index full");
    const Session s = open_session(dir);
    ASSERT_EQ(static_cast<int>(s.cameras[0].depth.size()), written);
    if (big)
      EXPECT_EQ(written, 5);
    else
      EXPECT_GT(written, 20);
    EXPECT_LE(fs::file_size(dir + "/cam0/depth.txt"), 2048u);
    // Nothing half written is left behind, and the session goes on once there is room.
    for (const auto& f : fs::directory_iterator(dir + "/cam0/depth"))
      EXPECT_EQ(f.path().filename().string().find(".tmp."), std::string::npos);
    auto a = SessionAppender::resume(dir, {"cam0"}, {small_intrinsics()});
    EXPECT_TRUE(a->add_depth(0, 1000.0, frame(3)));
    EXPECT_EQ(static_cast<int>(open_session(dir).cameras[0].depth.size()), written + 1);
  }
}

}  // namespace
}  // namespace breathcam
