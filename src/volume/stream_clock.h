#pragma once
// Internal to volume: which of several unsynchronised cameras are sending, for
// the streaming methods (heightfield, frame sync). One reference camera (the
// first sending; the next when it stops), duplicated or out-of-order frames
// refused, a camera silent for max_gap_s left out with a warning until it returns.
//
// With reference_by_phase the reference is instead the camera whose frames
// the others follow soonest, so that a sample at its frames waits least for
// theirs: chosen once every camera has sent kPhaseFrames frames (or, for one
// that never sends, max_gap_s after the first frame), from those first
// frames only, so that the choice does not depend on how the cameras'
// frames interleave. Each camera's interval is the median of its first
// intervals and its phase the median of its frames' offsets from that grid
// (robust to the capture jitter). Among the fastest cameras (interval within
// 10 % of the shortest), the one with the smallest largest wait, each other
// camera's wait being its phase after the candidate's, modulo its interval.
//
// Cameras' clocks differ by tens of ppm, so their phases drift (a whole
// interval in minutes). With recheck_s > 0 the choice is looked at again at
// the reference's first frame in each recheck_s of stream time, from every
// camera's latest kPhaseFrames frames at least kSettleS before it (frames
// that have surely come, however the cameras interleave), and the reference
// moves when another one's largest wait is shorter by a quarter interval.
// The samples are then at the old reference's frames up to that frame and at
// the new one's after it (is_reference(camera, t)).
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace breathcam::detail {

class StreamClock {
 public:
  static constexpr int kPhaseFrames = 5;
  static constexpr double kSettleS = 0.1;
  StreamClock(std::vector<std::string> names, double max_gap_s, bool reference_by_phase = false,
              double recheck_s = 0);
  /// Registers a frame of `camera` at `t`; false for a duplicated or
  /// out-of-order frame, which the caller ignores.
  bool accept(int camera, double t);
  bool is_reference(int camera) const { return camera == reference_; }
  /// Whether a sample is due at this frame: the reference's frames, the
  /// reference before the last move up to switch_t().
  bool is_reference(int camera, double t) const {
    return (camera == reference_ && t > switch_t_) || (camera == previous_ && t <= switch_t_);
  }
  /// The frame time at which the reference last moved (−∞: never).
  double switch_t() const { return switch_t_; }
  /// The reference camera; −1 until it is chosen.
  int reference() const { return reference_; }
  /// Chooses the reference now, with what has come (at the end of a short
  /// stream); a no-op once chosen or before any frame.
  void choose_reference();
  bool stopped(int camera) const { return cams_[camera].stopped; }
  /// Every camera still sending has a frame at or after t − slack (one that
  /// never sent is waited for max_gap_s, then not).
  bool ready(double t, double slack = 0) const;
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
    std::vector<double> first_t;  // its first kPhaseFrames frames' times
    std::deque<double> recent;    // its latest frames' times
  };
  // A camera's frame grid: its interval (0: unknown) and one instant on it.
  struct Grid {
    double interval = 0, phase = 0;
  };
  static Grid grid_of(const std::vector<double>& times);
  static double worst_wait(const std::vector<Grid>& g, size_t c);
  int by_phase(const std::vector<Grid>& g, int fallback) const;
  void recheck(double t);
  std::vector<std::string> names_;
  double max_gap_s_;
  std::vector<Camera> cams_;
  bool reference_by_phase_;
  double recheck_s_;
  std::vector<Grid> first_grid_;  // from each camera's first frames
  int reference_ = -1, previous_ = -1;
  double switch_t_ = -1e300;
  double now_ = -1e300, start_ = 1e300;
  std::vector<std::string> warnings_;
};

}  // namespace breathcam::detail
