// Test tool: one camera of a session written as a RealSense-layout ROS bag
// (tests/io/session_to_bag.h), for the command-line round trips in
// tests/app/cli_test.sh. The bag's first frame is read at 0 s; processing it
// with --offset CAMERA=T (T printed here: the camera's first time in
// depth.txt) gives the session's times back exactly.
//   session_to_bag SESSION CAMERA OUT.bag
#include <cstdio>
#include <exception>

#include "io/session_to_bag.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: session_to_bag SESSION CAMERA OUT.bag\n");
    return 2;
  }
  try {
    const auto r = breathcam::test::session_to_bag(argv[1], argv[2], argv[3]);
    std::printf("wrote %s: %d frames, %d with IR; first at %s s (--offset %s=%s)\n", argv[3],
                r.frames, r.ir_frames, r.first_text.c_str(), argv[2], r.first_text.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "session_to_bag: %s\n", e.what());
    return 1;
  }
  return 0;
}
