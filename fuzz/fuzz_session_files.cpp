// libFuzzer target: the session's own text and JSON files, each reader given
// the same bytes: a frame index (depth.txt), intrinsic.json, rig.json,
// board.json, reference.json, a volume.csv, an Azure Kinect calibration.json,
// and a whole session folder whose session.json is the input.
// breathcam::Error is the expected outcome of bad input.
#include <filesystem>

#include "fuzz_input.h"
#include "io/board_file.h"
#include "io/camera_file.h"
#include "io/error.h"
#include "io/frame_index.h"
#include "io/k4a_calibration.h"
#include "io/session.h"
#include "io/volume_csv.h"

namespace {

template <typename Fn>
void expect_only_errors(Fn&& fn) {
  try {
    fn();
  } catch (const breathcam::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace breathcam;
  const std::string path = fuzz::input_file(data, size, "input.txt");
  expect_only_errors([&] { read_frame_index(path); });
  expect_only_errors([&] { read_intrinsics(path); });
  expect_only_errors([&] { read_rig(path); });
  expect_only_errors([&] { read_board(path); });
  expect_only_errors([&] { read_reference(path); });
  expect_only_errors([&] { read_volume_csv(path); });
  expect_only_errors([&] {
    k4a_depth_intrinsics(std::string(reinterpret_cast<const char*>(data), size), "NFOV_UNBINNED",
                         "calibration.json");
  });
  const std::string session = std::filesystem::path(path).parent_path() / "session";
  std::filesystem::create_directories(session);
  fuzz::input_file(data, size, "session/session.json");
  expect_only_errors([&] { open_session(session); });
  return 0;
}
