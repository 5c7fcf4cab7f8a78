// libFuzzer target: the session's PNG images, read as depth and as IR.
// breathcam::Error is the expected outcome of bad input.
#include "fuzz_input.h"
#include "io/error.h"
#include "io/png.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = breathcam::fuzz::input_file(data, size, "input.png");
  try {
    breathcam::read_depth_png(path);
  } catch (const breathcam::Error&) {
  }
  try {
    breathcam::read_grey_png(path);
  } catch (const breathcam::Error&) {
  }
  return 0;
}
