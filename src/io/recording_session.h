#pragma once
/// Several recordings, one per camera, read together as one multi-camera
/// session: a FrameSource over all their frames in session-time order.
///
/// Clocks. Each file keeps its device's clock (io/recording.h). Devices that
/// are not synchronised have clocks that share nothing, and even
/// synchronised ones (Azure Kinect wired sync, RealSense hardware sync) keep
/// device timestamps from different origins; so every recording is aligned
/// by its start: its first depth frame is at 0 s of the session, plus the
/// camera's offset when one is given (`--offset CAM=SECONDS`, e.g. measured
/// from a common event). Session time t = device time − first device time +
/// offset, rounded to the nanosecond as a session's frame index writes it
/// (so that `import` and reading the recordings directly agree exactly).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "io/frame_source.h"

namespace breathcam {

struct RecordingSessionOptions {
  /// One name per recording, or empty: each file's name without its extension.
  std::vector<std::string> camera_names;
  /// Seconds added to a camera's session time (by camera name).
  std::map<std::string, double> offsets_s;
  bool load_ir = true;
};

/// True when the path names a recording format breathcam reads (.mkv, .bag).
bool is_recording_file(const std::string& path);

/// Opens every recording (.mkv: io/mkv_recording.h, .bag:
/// io/bag_recording.h). Errors (breathcam::Error): an unknown extension, a
/// recording without a frame, two cameras of the same name, an offset for a
/// camera that is not there, and whatever a reader refuses.
std::unique_ptr<FrameSource> open_recordings(const std::vector<std::string>& paths,
                                             const RecordingSessionOptions& options = {});

}  // namespace breathcam
