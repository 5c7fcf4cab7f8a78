#pragma once
/// Groups unsynchronised cameras' frames into sets, one frame a camera, for
/// methods that reconstruct each instant from whole frames (`poisson`).
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "io/types.h"
#include "volume/stream_clock.h"

namespace breathcam {

/// One frame of each camera that is sending; t_s is the mean of their times.
struct FrameSet {
  double t_s = 0;
  std::vector<std::shared_ptr<const Frame>> frames;
};

/// Streaming: frames in (capture order), sets out. One set for each frame of
/// the reference camera (the first camera sending), holding the other
/// cameras' frames nearest to it in time, once they are known. A camera
/// silent for `max_gap_s` is left out (with a warning) until it returns;
/// duplicated or out-of-order frames are ignored.
class FrameSync {
 public:
  FrameSync(int cameras, std::vector<std::string> names, double max_gap_s = 0.5);
  std::vector<FrameSet> push(std::shared_ptr<const Frame> frame);
  std::vector<FrameSet> finish();
  const std::vector<std::string>& warnings() const { return clock_.warnings(); }
  std::vector<std::string> cameras_used() const { return clock_.cameras_used(); }

 private:
  using Stream = std::deque<std::shared_ptr<const Frame>>;
  FrameSet make(const std::shared_ptr<const Frame>& ref) const;

  double max_gap_s_;
  std::vector<Stream> streams_;
  std::deque<std::shared_ptr<const Frame>> pending_;
  detail::StreamClock clock_;
};

}  // namespace breathcam
