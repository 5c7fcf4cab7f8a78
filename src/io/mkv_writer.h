#pragma once
/// Writes one camera's frames as an Azure Kinect recording, in the layout
/// k4arecorder writes (io/mkv_recording.h reads it): a DEPTH track and an
/// optional IR track, both 16-bit big-endian raw (`b16g`) in VFW mode, the
/// K4A_DEPTH_MODE of the image size, K4A_START_OFFSET_NS, and the
/// calibration.json attachment made from the intrinsics
/// (io/k4a_calibration.h). With libavformat. For round trips (a simulated
/// session through the vendor's format and back) and for test files.
#include <memory>
#include <string>

#include "io/types.h"

namespace breathcam {

class MkvWriter {
 public:
  /// intrinsics: the image size must be a K4A depth mode's (640 × 576,
  /// 320 × 288, 512 × 512, 1024 × 1024). Block timestamps are microseconds
  /// after start_s, which becomes K4A_START_OFFSET_NS (so that the reader's
  /// device time is the frame's t_s to the microsecond).
  MkvWriter(const std::string& path, const Intrinsics& intrinsics, bool with_ir, double start_s);
  ~MkvWriter();
  MkvWriter(const MkvWriter&) = delete;
  MkvWriter& operator=(const MkvWriter&) = delete;

  /// Frames in time order; the IR image is written when the writer has an IR
  /// track (its size must be the depth's).
  void add(const Frame& frame);
  /// Writes the index and closes the file; without it the file is cut short.
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace breathcam
