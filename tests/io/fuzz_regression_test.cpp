// Inputs the fuzz targets (fuzz/) found to break a reader, kept as regression
// tests: each must now be a clear breathcam::Error (or read cleanly), never a
// crash, a sanitizer report or another exception. Run under ASan + UBSan in CI.
#include <filesystem>

#include "io/bag_recording.h"
#include "io/camera_file.h"
#include "io/error.h"
#include "io/mkv_recording.h"
#include "test_util.h"

namespace breathcam {
namespace {

namespace fs = std::filesystem;

const fs::path kDir = fs::path(BREATHCAM_SOURCE_DIR) / "fuzz" / "regressions";

template <typename Fn>
void error_or_nothing(const fs::path& file, Fn&& read) {
  try {
    read(file.string());
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(file.filename().string()), std::string::npos) << e.what();
  }
}

TEST(FuzzRegressions, EveryFoundInputIsAClearError) {
  ASSERT_TRUE(fs::is_directory(kDir)) << kDir;
  int n = 0;
  for (const auto& entry : fs::directory_iterator(kDir)) {
    const fs::path p = entry.path();
    SCOPED_TRACE(p.filename().string());
    const std::string ext = p.extension().string();
    if (ext == ".bag") {
      error_or_nothing(p, [](const std::string& f) {
        auto s = open_bag_recording(f);
        while (s->next()) {
        }
      });
    } else if (ext == ".mkv") {
      error_or_nothing(p, [](const std::string& f) {
        auto s = open_mkv_recording(f);
        while (s->next()) {
        }
      });
    } else if (ext == ".json") {
      error_or_nothing(p, [](const std::string& f) { read_intrinsics(f); });
      error_or_nothing(p, [](const std::string& f) { read_rig(f); });
    } else {
      ADD_FAILURE() << "no reader for " << p;
    }
    ++n;
  }
  EXPECT_GE(n, 3);
}

}  // namespace
}  // namespace breathcam
