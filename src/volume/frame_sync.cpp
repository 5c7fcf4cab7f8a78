#include "volume/frame_sync.h"

#include <cmath>

#include "io/error.h"

namespace breathcam {

namespace {
std::vector<std::string> resized(std::vector<std::string> names, int n) {
  if (n < 1) throw Error("frame sync: no cameras");
  names.resize(n);
  return names;
}
}  // namespace

FrameSync::FrameSync(int cameras, std::vector<std::string> names, double max_gap_s)
    : max_gap_s_(max_gap_s),
      streams_(std::max(cameras, 0)),
      clock_(resized(std::move(names), cameras), max_gap_s) {}

std::vector<FrameSet> FrameSync::push(std::shared_ptr<const Frame> f) {
  if (f->camera < 0 || f->camera >= static_cast<int>(streams_.size()))
    throw Error("frame sync: frame of unknown camera " + std::to_string(f->camera));
  if (!clock_.accept(f->camera, f->t_s)) return {};  // duplicated or out of order
  streams_[f->camera].push_back(f);
  if (clock_.is_reference(f->camera)) pending_.push_back(f);

  std::vector<FrameSet> out;
  while (!pending_.empty() && clock_.ready(pending_.front()->t_s)) {
    out.push_back(make(pending_.front()));
    pending_.pop_front();
  }
  // Keep, for each camera, the last frame before the oldest pending instant and everything after.
  const double keep = pending_.empty() ? clock_.now() : pending_.front()->t_s;
  for (Stream& st : streams_)
    while (st.size() >= 2 && st[1]->t_s <= keep) st.pop_front();
  return out;
}

std::vector<FrameSet> FrameSync::finish() {
  std::vector<FrameSet> out;
  for (const auto& f : pending_) out.push_back(make(f));
  pending_.clear();
  return out;
}

FrameSet FrameSync::make(const std::shared_ptr<const Frame>& ref) const {
  FrameSet set;
  double sum = 0;
  for (const Stream& s : streams_) {
    std::shared_ptr<const Frame> best;
    for (const auto& f : s)
      if (!best || std::abs(f->t_s - ref->t_s) < std::abs(best->t_s - ref->t_s)) best = f;
    if (!best || std::abs(best->t_s - ref->t_s) > max_gap_s_) continue;
    sum += best->t_s;
    set.frames.push_back(best);
  }
  set.t_s = sum / set.frames.size();
  return set;
}

}  // namespace breathcam
