#include "io/frame_source.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "io/error.h"
#include "io/png.h"

namespace fs = std::filesystem;

namespace breathcam {

std::vector<std::pair<int, int64_t>> merge_by_time(const std::vector<std::vector<double>>& times) {
  std::vector<std::pair<int, int64_t>> order;
  size_t total = 0;
  for (const auto& t : times) total += t.size();
  order.reserve(total);
  for (size_t c = 0; c < times.size(); ++c)
    for (size_t i = 0; i < times[c].size(); ++i)
      order.emplace_back(static_cast<int>(c), static_cast<int64_t>(i));
  std::stable_sort(order.begin(), order.end(), [&](const auto& a, const auto& b) {
    const double ta = times[a.first][a.second], tb = times[b.first][b.second];
    if (ta != tb) return ta < tb;
    return a.first < b.first;
  });
  return order;
}

namespace {

// Finds the entry of `index` whose timestamp matches t within half a
// millisecond (auxiliary streams are written at the depth frame's instant).
const IndexEntry* find_at(const std::vector<IndexEntry>& index, double t) {
  auto it = std::lower_bound(index.begin(), index.end(), t - 5e-4,
                             [](const IndexEntry& e, double x) { return e.t_s < x; });
  if (it != index.end() && std::abs(it->t_s - t) <= 5e-4) return &*it;
  return nullptr;
}

class SessionFrameSource final : public FrameSource {
 public:
  SessionFrameSource(const Session& s, SessionSourceOptions o) : session_(s), options_(o) {
    std::vector<std::vector<double>> times;
    for (const auto& cam : session_.cameras) {
      cameras_.push_back({cam.name, cam.intrinsics});
      std::vector<double> t;
      t.reserve(cam.depth.size());
      for (const auto& e : cam.depth) t.push_back(e.t_s);
      times.push_back(std::move(t));
    }
    order_ = merge_by_time(times);
  }

  const std::vector<CameraInfo>& cameras() const override { return cameras_; }
  int64_t size_hint() const override { return static_cast<int64_t>(order_.size()); }

  std::optional<Frame> next() override {
    if (pos_ >= order_.size()) return std::nullopt;
    const auto [c, i] = order_[pos_++];
    const SessionCamera& cam = session_.cameras[c];
    const IndexEntry& e = cam.depth[i];
    const int w = cam.intrinsics.width, h = cam.intrinsics.height;
    Frame f;
    f.camera = c;
    f.index = i;
    f.t_s = e.t_s;
    f.depth = read_depth_png((fs::path(cam.folder) / e.path).string(), w, h);
    if (options_.load_ir && !cam.ir.empty())
      if (const IndexEntry* ir = find_at(cam.ir, e.t_s))
        f.ir = read_grey_png((fs::path(cam.folder) / ir->path).string(), w, h);
    if (options_.load_color && !cam.color.empty())
      if (const IndexEntry* col = find_at(cam.color, e.t_s))
        f.color = read_color_image((fs::path(cam.folder) / col->path).string(), w, h);
    return f;
  }

 private:
  Session session_;
  SessionSourceOptions options_;
  std::vector<CameraInfo> cameras_;
  std::vector<std::pair<int, int64_t>> order_;
  size_t pos_ = 0;
};

class MemoryFrameSource final : public FrameSource {
 public:
  MemoryFrameSource(std::vector<CameraInfo> cameras, std::vector<Frame> frames)
      : cameras_(std::move(cameras)), frames_(std::move(frames)) {
    for (const Frame& f : frames_)
      if (f.camera < 0 || f.camera >= static_cast<int>(cameras_.size()))
        throw Error("memory frame source: frame of unknown camera " + std::to_string(f.camera));
    std::stable_sort(frames_.begin(), frames_.end(), [](const Frame& a, const Frame& b) {
      return a.t_s != b.t_s ? a.t_s < b.t_s : a.camera < b.camera;
    });
  }
  const std::vector<CameraInfo>& cameras() const override { return cameras_; }
  int64_t size_hint() const override { return static_cast<int64_t>(frames_.size()); }
  std::optional<Frame> next() override {
    if (pos_ >= frames_.size()) return std::nullopt;
    return frames_[pos_++];
  }

 private:
  std::vector<CameraInfo> cameras_;
  std::vector<Frame> frames_;
  size_t pos_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> make_memory_source(std::vector<CameraInfo> cameras,
                                                std::vector<Frame> frames) {
  return std::make_unique<MemoryFrameSource>(std::move(cameras), std::move(frames));
}

std::unique_ptr<FrameSource> open_session_source(const Session& session,
                                                 SessionSourceOptions options) {
  return std::make_unique<SessionFrameSource>(session, options);
}

}  // namespace breathcam
