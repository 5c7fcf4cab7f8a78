#include "volume/stream_clock.h"

#include <algorithm>

namespace breathcam::detail {

StreamClock::StreamClock(std::vector<std::string> names, double max_gap_s)
    : names_(std::move(names)), max_gap_s_(max_gap_s), cams_(names_.size()) {}

bool StreamClock::accept(int camera, double t) {
  Camera& s = cams_[camera];
  if (t <= s.last_t) return false;
  now_ = std::max(now_, t);
  if (s.stopped) {
    s.stopped = false;
    warnings_.push_back(names_[camera] + " resumed at t = " + std::to_string(t) + " s");
  }
  s.last_t = t;
  ++s.frames;
  for (size_t c = 0; c < cams_.size(); ++c) {
    Camera& o = cams_[c];
    if (!o.stopped && o.frames > 0 && now_ - o.last_t > max_gap_s_) {
      o.stopped = true;
      warnings_.push_back(names_[c] + " stopped sending frames at t = " + std::to_string(o.last_t) +
                          " s; carrying on with the others");
    }
  }
  if (reference_ < 0 || cams_[reference_].stopped) reference_ = camera;
  return true;
}

bool StreamClock::ready(double t) const {
  for (const Camera& s : cams_) {
    if (s.stopped) continue;
    if (s.frames == 0) {
      if (now_ - t > max_gap_s_) continue;  // a camera that never sends is not waited for
      return false;
    }
    if (s.last_t < t) return false;
  }
  return true;
}

std::vector<std::string> StreamClock::cameras_stopped() const {
  std::vector<std::string> out;
  for (size_t c = 0; c < cams_.size(); ++c)
    if (cams_[c].stopped) out.push_back(names_[c]);
  return out;
}

std::vector<std::string> StreamClock::cameras_used() const {
  std::vector<std::string> out;
  for (size_t c = 0; c < cams_.size(); ++c)
    if (cams_[c].frames > 0) out.push_back(names_[c]);
  return out;
}

}  // namespace breathcam::detail
