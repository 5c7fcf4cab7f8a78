#include "io/recording_session.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "io/bag_recording.h"
#include "io/error.h"
#include "io/mkv_recording.h"

namespace breathcam {

namespace {

std::string extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

std::unique_ptr<FrameSource> open_one(const std::string& path, const RecordingOptions& o) {
  const std::string e = extension(path);
  if (e == ".mkv") return open_mkv_recording(path, o);
  if (e == ".bag") return open_bag_recording(path, o);
  fail(path,
       "is not a recording breathcam reads (.mkv from k4arecorder; .bag from the "
       "RealSense Viewer or rs-record)");
}

// A session time as a frame index holds it (spec §3: decimal seconds, the
// writer's 9 digits), so that a recording read directly and its imported
// session give the same times to the bit.
double on_index_grid(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9f", t);
  return std::strtod(buf, nullptr);
}

// A k-way merge of single-camera sources, each shifted to the session clock.
class MergedSource : public FrameSource {
 public:
  struct Input {
    std::unique_ptr<FrameSource> source;
    std::optional<Frame> head;  // the next frame, already read
    double shift_s = 0;         // session time − device time
  };

  explicit MergedSource(std::vector<Input> inputs) : inputs_(std::move(inputs)) {
    for (size_t k = 0; k < inputs_.size(); ++k) {
      CameraInfo c = inputs_[k].source->cameras().at(0);
      cameras_.push_back(c);
      const int64_t n = inputs_[k].source->size_hint();
      size_hint_ = size_hint_ < 0 || n < 0 ? (k == 0 ? n : -1) : size_hint_ + n;
    }
  }

  const std::vector<CameraInfo>& cameras() const override { return cameras_; }
  int64_t size_hint() const override { return size_hint_; }
  // The sources' warnings, each taken once, in the order they were noticed.
  const std::vector<std::string>& warnings() const override {
    for (size_t k = 0; k < inputs_.size(); ++k) {
      const std::vector<std::string>& w = inputs_[k].source->warnings();
      for (; seen_[k] < w.size(); ++seen_[k]) warnings_.push_back(w[seen_[k]]);
    }
    return warnings_;
  }

  std::optional<Frame> next() override {
    int best = -1;
    for (size_t k = 0; k < inputs_.size(); ++k)
      if (inputs_[k].head && (best < 0 || inputs_[k].head->t_s + inputs_[k].shift_s <
                                              inputs_[best].head->t_s + inputs_[best].shift_s))
        best = static_cast<int>(k);
    if (best < 0) return std::nullopt;
    Input& in = inputs_[best];
    std::optional<Frame> f = std::move(in.head);
    in.head = in.source->next();
    f->camera = best;
    f->t_s = on_index_grid(f->t_s + in.shift_s);
    return f;
  }

 private:
  std::vector<Input> inputs_;
  std::vector<CameraInfo> cameras_;
  int64_t size_hint_ = 0;
  mutable std::vector<std::string> warnings_;
  mutable std::vector<size_t> seen_ = std::vector<size_t>(inputs_.size(), 0);
};

}  // namespace

bool is_recording_file(const std::string& path) {
  const std::string e = extension(path);
  return e == ".mkv" || e == ".bag";
}

std::unique_ptr<FrameSource> open_recordings(const std::vector<std::string>& paths,
                                             const RecordingSessionOptions& o) {
  if (paths.empty()) throw Error("no recording given");
  if (!o.camera_names.empty() && o.camera_names.size() != paths.size())
    throw Error("recordings: " + std::to_string(paths.size()) + " recordings but " +
                std::to_string(o.camera_names.size()) + " camera names; give one name each");
  std::vector<MergedSource::Input> inputs;
  std::set<std::string> names;
  for (size_t k = 0; k < paths.size(); ++k) {
    RecordingOptions ro;
    ro.load_ir = o.load_ir;
    if (!o.camera_names.empty()) ro.camera_name = o.camera_names[k];
    MergedSource::Input in;
    in.source = open_one(paths[k], ro);
    const std::string& name = in.source->cameras().at(0).name;
    if (!names.insert(name).second)
      fail(paths[k], "its camera is named \"" + name +
                         "\" like another recording's; name each camera (--camera)");
    in.head = in.source->next();
    if (!in.head) fail(paths[k], "holds no depth frame");
    const auto off = o.offsets_s.find(name);
    in.shift_s = -in.head->t_s + (off == o.offsets_s.end() ? 0.0 : off->second);
    inputs.push_back(std::move(in));
  }
  for (const auto& [name, s] : o.offsets_s)
    if (!names.count(name))
      throw Error("--offset " + name + "=…: no recording's camera is named \"" + name + "\"");
  return std::make_unique<MergedSource>(std::move(inputs));
}

}  // namespace breathcam
