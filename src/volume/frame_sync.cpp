#include "volume/frame_sync.h"

#include <cmath>

#include "io/error.h"

namespace breathcam {

FrameSync::FrameSync(int cameras, std::vector<std::string> names, double max_gap_s)
    : names_(std::move(names)), max_gap_s_(max_gap_s), streams_(cameras) {
  if (cameras < 1) throw Error("frame sync: no cameras");
  names_.resize(cameras);
}

std::vector<std::string> FrameSync::cameras_used() const {
  std::vector<std::string> out;
  for (size_t c = 0; c < streams_.size(); ++c)
    if (streams_[c].frames_used > 0) out.push_back(names_[c]);
  return out;
}

std::vector<FrameSet> FrameSync::push(std::shared_ptr<const Frame> f) {
  if (f->camera < 0 || f->camera >= static_cast<int>(streams_.size()))
    throw Error("frame sync: frame of unknown camera " + std::to_string(f->camera));
  Stream& s = streams_[f->camera];
  if (f->t_s <= s.last_t) return {};
  now_ = std::max(now_, f->t_s);
  if (s.stopped) {
    s.stopped = false;
    warnings_.push_back(names_[f->camera] + " resumed at t = " + std::to_string(f->t_s) + " s");
  }
  s.frames.push_back(f);
  s.last_t = f->t_s;
  ++s.frames_used;
  for (size_t c = 0; c < streams_.size(); ++c) {
    Stream& o = streams_[c];
    if (!o.stopped && o.frames_used > 0 && now_ - o.last_t > max_gap_s_) {
      o.stopped = true;
      warnings_.push_back(names_[c] + " stopped sending frames at t = " + std::to_string(o.last_t) +
                          " s; carrying on with the others");
    }
  }
  if (reference_ < 0 || streams_[reference_].stopped) reference_ = f->camera;
  if (f->camera == reference_) pending_.push_back(f);

  std::vector<FrameSet> out;
  while (!pending_.empty() && ready(pending_.front()->t_s)) {
    out.push_back(make(pending_.front()));
    pending_.pop_front();
  }
  // Keep, for each camera, the last frame before the oldest pending instant and everything after.
  const double keep = pending_.empty() ? now_ : pending_.front()->t_s;
  for (Stream& st : streams_)
    while (st.frames.size() >= 2 && st.frames[1]->t_s <= keep) st.frames.pop_front();
  return out;
}

std::vector<FrameSet> FrameSync::finish() {
  std::vector<FrameSet> out;
  for (const auto& f : pending_) out.push_back(make(f));
  pending_.clear();
  return out;
}

bool FrameSync::ready(double t) const {
  for (const Stream& s : streams_) {
    if (s.stopped) continue;
    if (s.frames_used == 0) {
      if (now_ - t > max_gap_s_) continue;  // a camera that never sends is not waited for
      return false;
    }
    if (s.last_t < t) return false;
  }
  return true;
}

FrameSet FrameSync::make(const std::shared_ptr<const Frame>& ref) const {
  FrameSet set;
  double sum = 0;
  for (const Stream& s : streams_) {
    std::shared_ptr<const Frame> best;
    for (const auto& f : s.frames)
      if (!best || std::abs(f->t_s - ref->t_s) < std::abs(best->t_s - ref->t_s)) best = f;
    if (!best || std::abs(best->t_s - ref->t_s) > max_gap_s_) continue;
    sum += best->t_s;
    set.frames.push_back(best);
  }
  set.t_s = sum / set.frames.size();
  return set;
}

}  // namespace breathcam
