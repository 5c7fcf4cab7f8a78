#include "net/network_source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <future>
#include <map>
#include <set>

#include "io/detail/median.h"
#include "io/error.h"
#include "net/clock_sync.h"
#include "net/frame_link.h"

namespace breathcam::net {

namespace {

using Clock = std::chrono::steady_clock;

class NetworkSource : public FrameSource {
 public:
  NetworkSource(const std::vector<std::string>& endpoints, const NetworkSourceOptions& o)
      : sub_(endpoints, o.curve), o_(o) {
    const size_t want = o.cameras > 0 ? static_cast<size_t>(o.cameras) : endpoints.size();
    const auto t0 = Clock::now();
    while (cameras_.size() < want && !stopped()) {
      const double waited = seconds_since(t0);
      if (waited > o.wait_s) break;
      take(sub_.receive(std::min(0.2, o.wait_s - waited)));
    }
    if (cameras_.size() < want) {
      std::string seen;
      for (const CameraInfo& c : cameras_) seen += (seen.empty() ? "" : ", ") + c.name;
      if (stopped())
        throw Error("stopped while waiting for the capture agents (" +
                    std::to_string(cameras_.size()) + " of " + std::to_string(want) +
                    " cameras had sent a frame)");
      const std::vector<std::string> problems = sub_.link_problems();
      throw Error(std::to_string(cameras_.size()) + " of " + std::to_string(want) +
                  " cameras sent a frame within " + std::to_string(static_cast<int>(o.wait_s)) +
                  " s" + (seen.empty() ? "" : " (" + seen + ")") + " on " + join(endpoints) +
                  (problems.empty() ? "; is every agent running (breathcam capture --publish …)?"
                                    : "; " + join(problems)));
    }
    // Cameras in name order, whichever agent answered first: the same order
    // (and so the same reference camera) on every run.
    std::vector<size_t> order(cameras_.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return cameras_[a].name < cameras_[b].name; });
    std::vector<CameraInfo> cameras;
    std::vector<std::deque<std::pair<Frame, Clock::time_point>>> queues;
    for (size_t k = 0; k < order.size(); ++k) {
      cameras.push_back(cameras_[order[k]]);
      queues.push_back(std::move(queues_[order[k]]));
      for (auto& q : queues.back()) q.first.camera = static_cast<int>(k);
      index_[cameras.back().name] = k;
    }
    cameras_.swap(cameras);
    queues_.swap(queues);
    if (o.server_clock) {
      // Each agent's clock, before its frames are given out.
      endpoints_ = endpoints;
      measure_clocks(8, 0.5);
      for (const CameraInfo& c : cameras_)
        if (clocks_[c.name].empty())
          throw Error(c.name +
                      ": its agent's clock did not answer (at --publish port + 1); "
                      "is it a breathcam capture agent?");
      for (size_t c = 0; c < queues_.size(); ++c)
        for (auto& q : queues_[c]) q.first.t_s = to_server(cameras_[c].name, q.first.t_s);
      last_clock_ = Clock::now();
    }
    started_ = true;
    last_frame_ = Clock::now();
  }

  const std::vector<CameraInfo>& cameras() const override { return cameras_; }
  const std::vector<std::string>& warnings() const override { return warnings_; }

  std::optional<Frame> next() override {
    for (;;) {
      // Give out the earliest queued frame once nothing earlier can still
      // come: every other camera has a frame queued, or its next frame cannot
      // be this early (earliest_next: a camera captures at its rate, and a
      // lost frame only delays the next); or once it has waited reorder_s (a
      // camera gone quiet).
      int best = -1;
      for (size_t c = 0; c < queues_.size(); ++c)
        if (!queues_[c].empty() &&
            (best < 0 || queues_[c].front().first.t_s < queues_[best].front().first.t_s))
          best = static_cast<int>(c);
      bool nothing_earlier = best >= 0;
      for (size_t c = 0; c < queues_.size() && nothing_earlier; ++c) {
        if (!queues_[c].empty()) continue;
        nothing_earlier = earliest_next(c) > queues_[best].front().first.t_s;
      }
      if (best >= 0 && (nothing_earlier || ended_ ||
                        seconds_since(queues_[best].front().second) >= o_.reorder_s)) {
        Frame f = std::move(queues_[best].front().first);
        queues_[best].pop_front();
        if (f.t_s <= last_t_[best]) {
          if (skipped_++ == 0)
            warnings_.push_back(cameras_[best].name +
                                ": frames at times already given out skipped (an agent "
                                "restarted with an earlier clock?)");
          continue;
        }
        if (given_[best] > 0) {
          std::deque<double>& d = intervals_[best];
          d.push_back(f.t_s - last_t_[best]);
          if (d.size() > 15) d.pop_front();
        }
        last_t_[best] = f.t_s;
        f.index = given_[best]++;
        return f;
      }
      if (ended_) return std::nullopt;
      if (o_.server_clock && seconds_since(last_clock_) > o_.clock_refresh_s) {
        measure_clocks(3, 0.2);
        last_clock_ = Clock::now();
      }
      // Idle: no frame came for idle_end_s; not merely none taken while the
      // caller was busy (a slow disk), with frames waiting: one look first.
      bool idle = o_.idle_end_s > 0 && seconds_since(last_frame_) > o_.idle_end_s;
      if (idle) {
        take(sub_.receive(0));
        idle = seconds_since(last_frame_) > o_.idle_end_s;
      }
      if (stopped() || idle ||
          (o_.duration_s > 0 && first_t_ && seconds_since(*first_t_) > o_.duration_s)) {
        ended_ = true;
        continue;
      }
      take(sub_.receive(best >= 0 ? 0.02 : 0.1));
    }
  }

  std::vector<NetworkCameraCount> counts() const {
    std::vector<NetworkCameraCount> out;
    for (const LinkCameraStats& s : sub_.stats()) {
      NetworkCameraCount c{s.camera, s.received, s.lost, s.runs};
      const auto it = clocks_.find(s.camera);
      if (it != clocks_.end() && !it->second.empty()) {
        const Line& l = lines_.at(s.camera);
        c.clock_offset_s = l.a + l.b * it->second.back().server_t_s;
        c.clock_uncertainty_s = it->second.back().uncertainty_s;
        c.clock_drift_ppm = l.b * 1e6;
        c.clock_estimates = static_cast<int>(it->second.size());
      }
      out.push_back(c);
    }
    return out;
  }

 private:
  static double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  }
  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& e : v) s += (s.empty() ? "" : ", ") + e;
    return s;
  }
  bool stopped() const { return o_.stop && o_.stop(); }
  // The earliest camera c's next frame can be captured, s on the frames'
  // clock: its usual interval (the median of its latest) after its last,
  // less 3 σ of the intervals' scatter (1.4826 × their median absolute
  // deviation: a lost frame's double interval does not count), at least 1 ms
  // and at most a quarter of the interval. −∞ before it has three intervals.
  double earliest_next(size_t c) const {
    if (intervals_[c].size() < 3) return -1e300;
    std::vector<double> v(intervals_[c].begin(), intervals_[c].end());
    const double usual = detail::median(v);
    for (double& x : v) x = std::abs(x - usual);
    const double margin = std::clamp(3 * 1.4826 * detail::median(v), 0.001, 0.25 * usual);
    return last_t_[c] + usual - margin;
  }

  void take(std::optional<WireFrame> f) {
    for (std::string& e : sub_.take_events()) warnings_.push_back(std::move(e));
    if (!f) return;
    last_frame_ = Clock::now();
    if (!first_t_) first_t_ = last_frame_;
    auto it = index_.find(f->camera);
    if (it == index_.end()) {
      if (started_) {
        if (unknown_.insert(f->camera).second)
          warnings_.push_back(f->camera + ": a camera that was not there at the start; ignored");
        return;
      }
      it = index_.emplace(f->camera, cameras_.size()).first;
      cameras_.push_back({f->camera, f->intrinsics});
      queues_.emplace_back();
      given_.push_back(0);
      last_t_.push_back(-1e300);
      intervals_.emplace_back();
    }
    const size_t c = it->second;
    // A restarted agent's clock starts again: its estimates so far are of
    // another clock. Measured again before its frames go on.
    const auto run = runs_.find(f->camera);
    if (run != runs_.end() && run->second != f->run && started_ && o_.server_clock)
      reclock_.insert(f->camera);
    runs_[f->camera] = f->run;
    if (reclock_.count(f->camera) && !measure_again(f->camera)) {
      if (unclocked_++ == 0)
        warnings_.push_back(f->camera +
                            ": its restarted agent's clock did not answer: its frames are "
                            "dropped until it does");
      return;
    }
    Frame fr;
    fr.camera = static_cast<int>(c);
    fr.t_s = started_ && o_.server_clock ? to_server(f->camera, f->t_s) : f->t_s;
    fr.depth = std::move(f->depth);
    fr.ir = std::move(f->ir);
    queues_[c].emplace_back(std::move(fr), last_frame_);
  }

  static double server_now() {
    return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
  }

  // Asks every agent's clock, all at once (one thread each: the frames wait
  // for the slowest agent, not for their sum); keeps the last 12 estimates
  // of each camera.
  void measure_clocks(int exchanges, double timeout_s) {
    std::vector<std::optional<CurveClient>> curves(endpoints_.size());
    std::vector<std::future<std::optional<ClockOffset>>> asked;
    for (size_t k = 0; k < endpoints_.size(); ++k) {
      if (o_.curve) curves[k] = client_for(*o_.curve, endpoints_[k]);
      asked.push_back(std::async(std::launch::async, [&, k] {
        return measure_clock_offset(clock_endpoint(endpoints_[k]), exchanges, timeout_s, server_now,
                                    curves[k] ? &*curves[k] : nullptr);
      }));
    }
    std::vector<std::optional<ClockOffset>> answers;
    // (Should one throw, the other futures still join their threads as they go.)
    for (auto& a : asked) answers.push_back(a.get());
    for (size_t k = 0; k < endpoints_.size(); ++k) record_clock(endpoints_[k], answers[k]);
  }
  void measure_clock(const std::string& e, int exchanges, double timeout_s) {
    std::optional<CurveClient> curve;
    if (o_.curve) curve = client_for(*o_.curve, e);
    record_clock(e, measure_clock_offset(clock_endpoint(e), exchanges, timeout_s, server_now,
                                         curve ? &*curve : nullptr));
  }
  void record_clock(const std::string& e, const std::optional<ClockOffset>& o) {
    if (!o || reclock_.count(o->camera)) return;  // a restarted agent's: measure_again's
    endpoint_of_[o->camera] = e;
    std::vector<ClockOffset>& v = clocks_[o->camera];
    v.push_back(*o);
    if (v.size() > 12) v.erase(v.begin());
    lines_[o->camera] = fit(v);  // fitted once per measurement, not per frame
  }
  // A restarted agent's clock from scratch; false (the caller drops its
  // frame) while it does not answer.
  bool measure_again(const std::string& camera) {
    // At most once a second: each try may wait 8 × 0.2 s for an answer.
    if (const auto t = reclock_tried_.find(camera);
        t != reclock_tried_.end() && seconds_since(t->second) < 1)
      return false;
    reclock_tried_[camera] = Clock::now();
    reclock_.erase(camera);
    clocks_.erase(camera);
    lines_.erase(camera);
    const auto e = endpoint_of_.find(camera);
    if (e != endpoint_of_.end()) measure_clock(e->second, 8, 0.2);
    if (lines_.count(camera)) {
      warnings_.push_back(camera + ": its restarted agent's clock measured again");
      return true;
    }
    reclock_.insert(camera);
    return false;
  }

  // offset(t) = a + b·t (t: server time), least squares through the estimates,
  // each weighted by 1 / uncertainty² (a constant with one estimate).
  struct Line {
    double a = 0, b = 0;
  };
  static Line fit(const std::vector<ClockOffset>& v) {
    double sw = 0, st = 0, so = 0;
    for (const ClockOffset& c : v) {
      const double w = 1 / std::max(1e-12, c.uncertainty_s * c.uncertainty_s);
      sw += w, st += w * c.server_t_s, so += w * c.offset_s;
    }
    const double tm = st / sw, om = so / sw;
    double stt = 0, sto = 0;
    for (const ClockOffset& c : v) {
      const double w = 1 / std::max(1e-12, c.uncertainty_s * c.uncertainty_s);
      stt += w * (c.server_t_s - tm) * (c.server_t_s - tm);
      sto += w * (c.server_t_s - tm) * (c.offset_s - om);
    }
    // A slope only once the estimates span a second or more.
    const double b =
        v.size() >= 2 && v.back().server_t_s - v.front().server_t_s >= 1 && stt > 0 ? sto / stt : 0;
    return {om - b * tm, b};
  }

  // An agent time on the server's clock: t_server = t_agent − offset(t_server).
  double to_server(const std::string& camera, double t_agent) const {
    const auto it = lines_.find(camera);
    if (it == lines_.end()) return t_agent;
    const Line& l = it->second;
    return (t_agent - l.a) / (1 + l.b);
  }

  FrameSubscriber sub_;
  NetworkSourceOptions o_;
  std::vector<std::string> endpoints_;
  std::map<std::string, std::vector<ClockOffset>> clocks_;
  std::map<std::string, Line> lines_;               // fit(clocks_[camera])
  std::map<std::string, std::string> endpoint_of_;  // camera → its agent's endpoint
  std::map<std::string, std::string> runs_;         // camera → its agent's run
  std::set<std::string> reclock_;                   // restarted, clock not measured yet
  std::map<std::string, Clock::time_point> reclock_tried_;
  uint64_t unclocked_ = 0;  // frames dropped for that
  Clock::time_point last_clock_;
  std::vector<CameraInfo> cameras_;
  std::map<std::string, size_t> index_;
  std::set<std::string> unknown_;  // cameras that came late, warned of once
  std::vector<std::deque<std::pair<Frame, Clock::time_point>>> queues_;
  std::vector<int64_t> given_;
  std::vector<double> last_t_;
  std::vector<std::deque<double>> intervals_;  // each camera's latest intervals given out, s
  std::vector<std::string> warnings_;
  std::optional<Clock::time_point> first_t_;
  Clock::time_point last_frame_;
  bool started_ = false, ended_ = false;  // started: the cameras are known
  uint64_t skipped_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_network_source(const std::vector<std::string>& endpoints,
                                                 const NetworkSourceOptions& options) {
  return std::make_unique<NetworkSource>(endpoints, options);
}

std::string clock_text(const NetworkCameraCount& c) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%+.6f s ± %.2f ms, drift %+.0f ppm", c.clock_offset_s,
                1e3 * c.clock_uncertainty_s, c.clock_drift_ppm);
  return buf;
}

std::vector<NetworkCameraCount> network_counts(const FrameSource& source) {
  const auto* n = dynamic_cast<const NetworkSource*>(&source);
  return n ? n->counts() : std::vector<NetworkCameraCount>{};
}

}  // namespace breathcam::net
