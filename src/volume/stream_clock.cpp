#include "volume/stream_clock.h"

#include <algorithm>
#include <cmath>

namespace breathcam::detail {

StreamClock::StreamClock(std::vector<std::string> names, double max_gap_s, bool reference_by_phase)
    : names_(std::move(names)),
      max_gap_s_(max_gap_s),
      cams_(names_.size()),
      reference_by_phase_(reference_by_phase) {}

namespace {
double median(std::vector<double> v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}
}  // namespace

int StreamClock::by_phase(int fallback) const {
  double shortest = 0;
  for (const Camera& c : cams_)
    if (!c.stopped && c.interval > 0 && (shortest == 0 || c.interval < shortest))
      shortest = c.interval;
  if (shortest == 0) return fallback;
  int best = -1;
  double best_wait = 0;
  for (size_t c = 0; c < cams_.size(); ++c) {
    const Camera& r = cams_[c];
    if (r.stopped || !(r.interval > 0) || r.interval > 1.1 * shortest) continue;
    double wait = 0;  // the longest any other camera makes a sample at r's frames wait
    for (size_t d = 0; d < cams_.size(); ++d) {
      const Camera& o = cams_[d];
      if (d == c || o.stopped || !(o.interval > 0)) continue;
      double phase = std::fmod(o.phase - r.phase, o.interval);
      if (phase < 0) phase += o.interval;
      wait = std::max(wait, phase);
    }
    if (best < 0 || wait < best_wait) best = static_cast<int>(c), best_wait = wait;
  }
  return best < 0 ? fallback : best;
}

void StreamClock::choose_reference() {
  if (reference_ >= 0) return;
  int first = -1;  // the camera whose first frame came first
  for (size_t c = 0; c < cams_.size(); ++c)
    if (cams_[c].frames > 0 && (first < 0 || cams_[c].first_t[0] < cams_[first].first_t[0]))
      first = static_cast<int>(c);
  if (first >= 0) reference_ = by_phase(first);
}

bool StreamClock::accept(int camera, double t) {
  Camera& s = cams_[camera];
  if (t <= s.last_t) return false;
  now_ = std::max(now_, t);
  start_ = std::min(start_, t);
  if (s.first_t.size() < kPhaseFrames) {
    s.first_t.push_back(t);
    if (s.first_t.size() == kPhaseFrames) {
      std::vector<double> v;
      for (size_t k = 1; k < s.first_t.size(); ++k) v.push_back(s.first_t[k] - s.first_t[k - 1]);
      s.interval = median(v);  // a lost frame's double interval does not move it
      v.clear();
      for (double x : s.first_t)
        v.push_back(x - std::round((x - s.first_t[0]) / s.interval) * s.interval);
      s.phase = median(v);
    }
  }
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
  if (!reference_by_phase_) {
    if (reference_ < 0 || cams_[reference_].stopped) reference_ = camera;
  } else if (reference_ >= 0 && cams_[reference_].stopped) {
    reference_ = by_phase(camera);
  } else if (reference_ < 0) {
    bool known = true;  // every camera has sent its first frames, or is not waited for
    for (const Camera& c : cams_)
      known &=
          c.stopped || c.frames >= kPhaseFrames || (c.frames == 0 && now_ - start_ > max_gap_s_);
    if (known) choose_reference();
  }
  return true;
}

bool StreamClock::ready(double t, double slack) const {
  for (const Camera& s : cams_) {
    if (s.stopped) continue;
    if (s.frames == 0) {
      if (now_ - t > max_gap_s_) continue;  // a camera that never sends is not waited for
      return false;
    }
    if (s.last_t < t - slack) return false;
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
