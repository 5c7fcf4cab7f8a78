#pragma once
// Internal to volume: which of several unsynchronised cameras are sending, for
// the streaming methods (heightfield, frame sync). One reference camera (the
// first sending; the next when it stops), duplicated or out-of-order frames
// refused, a camera silent for max_gap_s left out with a warning until it returns.
#include <cstdint>
#include <string>
#include <vector>

namespace breathcam::detail {

class StreamClock {
 public:
  StreamClock(std::vector<std::string> names, double max_gap_s);
  /// Registers a frame of `camera` at `t`; false for a duplicated or
  /// out-of-order frame, which the caller ignores.
  bool accept(int camera, double t);
  bool is_reference(int camera) const { return camera == reference_; }
  bool stopped(int camera) const { return cams_[camera].stopped; }
  /// Every camera still sending has a frame at or after t (one that never
  /// sent is waited for max_gap_s, then not).
  bool ready(double t) const;
  /// The newest frame time of any camera.
  double now() const { return now_; }
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// Cameras that sent at least one frame.
  std::vector<std::string> cameras_used() const;
  /// Cameras left out now (they stopped sending).
  std::vector<std::string> cameras_stopped() const;

 private:
  struct Camera {
    double last_t = -1e300;
    int64_t frames = 0;
    bool stopped = false;
  };
  std::vector<std::string> names_;
  double max_gap_s_;
  std::vector<Camera> cams_;
  int reference_ = -1;
  double now_ = -1e300;
  std::vector<std::string> warnings_;
};

}  // namespace breathcam::detail
