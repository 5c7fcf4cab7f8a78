#pragma once
/// A time-ordered stream of frames from every camera of a recording, whatever
/// produces them: a session directory, the simulator, one day a live camera.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/session.h"
#include "io/types.h"

namespace breathcam {

/// Name and intrinsics of one camera of a frame source.
struct CameraInfo {
  std::string name;
  Intrinsics intrinsics;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual const std::vector<CameraInfo>& cameras() const = 0;
  /// The next frame in capture-time order (ties: lower camera index first),
  /// or nullopt at the end of the recording.
  virtual std::optional<Frame> next() = 0;
  /// Frames in the whole stream, when known in advance (else -1); for progress.
  virtual int64_t size_hint() const { return -1; }
  /// What the source noticed while reading so far (a recording cut short,
  /// frames out of order), each naming the file; empty for most sources.
  virtual const std::vector<std::string>& warnings() const {
    static const std::vector<std::string> none;
    return none;
  }
};

/// Merges per-camera timestamp lists into one capture-time order.
/// Returns (camera, frame) pairs; ties go to the lower camera index.
std::vector<std::pair<int, int64_t>> merge_by_time(const std::vector<std::vector<double>>& times);

/// Frames held in memory, replayed in capture-time order (sorted on construction).
std::unique_ptr<FrameSource> make_memory_source(std::vector<CameraInfo> cameras,
                                                std::vector<Frame> frames);

struct SessionSourceOptions {
  bool load_ir = true;      ///< attach IR images when the camera has them
  bool load_color = false;  ///< attach colour images when the camera has them
};

/// Frames of a session directory. Images are read lazily; a bad image throws
/// Error naming the file.
std::unique_ptr<FrameSource> open_session_source(const Session& session,
                                                 SessionSourceOptions options = {});

}  // namespace breathcam
