// libFuzzer target: a RealSense bag (io/bag_recording.h), opened and read to
// its end. breathcam::Error is the expected outcome of bad input.
#include "fuzz_input.h"
#include "io/bag_recording.h"
#include "io/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = breathcam::fuzz::input_file(data, size, "input.bag");
  try {
    auto src = breathcam::open_bag_recording(path);
    for (int n = 0; n < 64 && src->next(); ++n) {
    }
  } catch (const breathcam::Error&) {
  }
  return 0;
}
