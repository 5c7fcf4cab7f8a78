// Test tool: one camera of a session written as an Azure Kinect recording
// (io/mkv_writer.h), for the command-line round trips in tests/app/cli_test.sh.
//   session_to_mkv SESSION CAMERA OUT.mkv
#include <cstdio>

#include "io/error.h"
#include "io/frame_source.h"
#include "io/mkv_writer.h"
#include "io/session.h"

int main(int argc, char** argv) {
  using namespace breathcam;
  if (argc != 4) {
    std::fprintf(stderr, "usage: session_to_mkv SESSION CAMERA OUT.mkv\n");
    return 2;
  }
  try {
    const Session s = open_session(argv[1]);
    auto src = open_session_source(s);
    int cam = -1;
    for (size_t k = 0; k < src->cameras().size(); ++k)
      if (src->cameras()[k].name == argv[2]) cam = static_cast<int>(k);
    if (cam < 0) throw Error(std::string(argv[1]) + ": no camera " + argv[2]);
    const bool ir = !s.cameras[cam].ir.empty();
    MkvWriter w(argv[3], src->cameras()[cam].intrinsics, ir, 0.0);
    int n = 0;
    while (auto f = src->next())
      if (f->camera == cam) w.add(*f), ++n;
    w.finish();
    std::printf("wrote %s: %d frames\n", argv[3], n);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "session_to_mkv: %s\n", e.what());
    return 1;
  }
  return 0;
}
