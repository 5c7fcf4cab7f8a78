// libFuzzer target: an Azure Kinect MKV recording (io/mkv_recording.h), opened
// and read to its end. breathcam::Error is the expected outcome of bad input;
// anything else (a crash, a sanitizer report, another exception) is a bug.
#include "fuzz_input.h"
#include "io/error.h"
#include "io/mkv_recording.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = breathcam::fuzz::input_file(data, size, "input.mkv");
  try {
    auto src = breathcam::open_mkv_recording(path);
    for (int n = 0; n < 64 && src->next(); ++n) {
    }
  } catch (const breathcam::Error&) {
  }
  return 0;
}
