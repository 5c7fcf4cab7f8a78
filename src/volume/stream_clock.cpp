#include "volume/stream_clock.h"

#include <algorithm>
#include <cmath>

#include "io/detail/median.h"

namespace breathcam::detail {

StreamClock::StreamClock(std::vector<std::string> names, double max_gap_s, bool reference_by_phase,
                         double recheck_s)
    : names_(std::move(names)),
      max_gap_s_(max_gap_s),
      cams_(names_.size()),
      reference_by_phase_(reference_by_phase),
      recheck_s_(recheck_s),
      first_grid_(names_.size()) {}

StreamClock::Grid StreamClock::grid_of(const std::vector<double>& t) {
  if (t.size() < 3) return {};
  std::vector<double> v;
  for (size_t k = 1; k < t.size(); ++k) v.push_back(t[k] - t[k - 1]);
  Grid g;
  g.interval = median(v);  // a lost frame's double interval does not move it
  v.clear();
  for (double x : t) v.push_back(x - std::round((x - t[0]) / g.interval) * g.interval);
  g.phase = median(v);
  return g;
}

double StreamClock::worst_wait(const std::vector<Grid>& g, size_t c) {
  double wait = 0;  // the longest any other camera makes a sample at c's frames wait
  for (size_t d = 0; d < g.size(); ++d) {
    if (d == c || !(g[d].interval > 0)) continue;
    double phase = std::fmod(g[d].phase - g[c].phase, g[d].interval);
    if (phase < 0) phase += g[d].interval;
    wait = std::max(wait, phase);
  }
  return wait;
}

int StreamClock::by_phase(const std::vector<Grid>& g, int fallback) const {
  std::vector<Grid> live = g;  // stopped cameras left out
  double shortest = 0;
  for (size_t c = 0; c < cams_.size(); ++c) {
    if (cams_[c].stopped) live[c] = {};
    if (live[c].interval > 0 && (shortest == 0 || live[c].interval < shortest))
      shortest = live[c].interval;
  }
  if (shortest == 0) return fallback;
  int best = -1;
  double best_wait = 0;
  for (size_t c = 0; c < cams_.size(); ++c) {
    if (!(live[c].interval > 0) || live[c].interval > 1.1 * shortest) continue;
    const double wait = worst_wait(live, c);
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
  if (first >= 0) reference_ = by_phase(first_grid_, first);
}

void StreamClock::recheck(double t) {
  std::vector<Grid> g(cams_.size());
  for (size_t c = 0; c < cams_.size(); ++c) {
    std::vector<double> times;  // its latest frames that have surely come by now
    for (double x : cams_[c].recent)
      if (x <= t - kSettleS) times.push_back(x);
    if (times.size() > kPhaseFrames) times.erase(times.begin(), times.end() - kPhaseFrames);
    if (!cams_[c].stopped) g[c] = grid_of(times);
  }
  if (!(g[reference_].interval > 0)) return;
  const int best = by_phase(g, reference_);
  if (best == reference_ ||
      worst_wait(g, best) > worst_wait(g, reference_) - 0.25 * g[reference_].interval)
    return;
  previous_ = reference_;
  switch_t_ = t;
  reference_ = best;
}

bool StreamClock::accept(int camera, double t) {
  Camera& s = cams_[camera];
  if (t <= s.last_t) return false;
  const double previous_t = s.last_t;
  now_ = std::max(now_, t);
  start_ = std::min(start_, t);
  if (s.first_t.size() < kPhaseFrames) {
    s.first_t.push_back(t);
    if (s.first_t.size() == kPhaseFrames) first_grid_[camera] = grid_of(s.first_t);
  }
  if (recheck_s_ > 0) {
    s.recent.push_back(t);
    if (s.recent.size() > 4 * kPhaseFrames) s.recent.pop_front();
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
    reference_ = by_phase(first_grid_, camera);
    previous_ = -1;
  } else if (reference_ < 0) {
    bool known = true;  // every camera has sent its first frames, or is not waited for
    for (const Camera& c : cams_)
      known &=
          c.stopped || c.frames >= kPhaseFrames || (c.frames == 0 && now_ - start_ > max_gap_s_);
    if (known) choose_reference();
  } else if (recheck_s_ > 0 && camera == reference_ &&
             std::floor(t / recheck_s_) > std::floor(previous_t / recheck_s_)) {
    recheck(t);  // the reference's first frame in this recheck_s of stream time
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
