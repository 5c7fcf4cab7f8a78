#include "io/bag_recording.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <tuple>

#include "io/detail/bag_messages.h"
#include "io/detail/ros_messages.h"
#include "io/error.h"

namespace breathcam {

namespace {

using detail::BagMessage;
using detail::BagMessages;
using detail::BagTopic;
using detail::RosImage;
using detail::RosType;

const bool kLittleEndianHost = [] {
  const uint16_t one = 1;
  uint8_t first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}();

std::string count(size_t n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

std::string seconds(double t) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6f s", t);
  return buf;
}

// A stream's image topic, "/device_D/sensor_S/<Kind>_N/image/data".
struct StreamTopic {
  std::string image;          ///< the whole topic
  std::string device_sensor;  ///< "/device_D/sensor_S"
  int device = 0, sensor = 0, n = 0;
};

// "<prefix><digits>" → the number, else -1.
int numbered(const std::string& part, const std::string& prefix) {
  if (part.size() <= prefix.size() || part.compare(0, prefix.size(), prefix) != 0) return -1;
  int n = 0;
  for (size_t i = prefix.size(); i < part.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(part[i])) || n > 100000) return -1;
    n = 10 * n + (part[i] - '0');
  }
  return n;
}

// The topics "/device_D/sensor_S/<kind>_N/image/data", by device, sensor and N.
std::vector<StreamTopic> image_topics(const std::vector<BagTopic>& topics,
                                      const std::string& kind) {
  const std::string tail = "/image/data";
  std::vector<StreamTopic> out;
  for (const BagTopic& t : topics) {
    const std::string& name = t.name;
    if (name.size() <= tail.size() + 1 || name[0] != '/' ||
        name.compare(name.size() - tail.size(), tail.size(), tail) != 0)
      continue;
    std::vector<std::string> parts(1);
    for (size_t i = 1; i < name.size() - tail.size(); ++i) {
      if (name[i] == '/')
        parts.emplace_back();
      else
        parts.back().push_back(name[i]);
    }
    if (parts.size() != 3) continue;
    const int device = numbered(parts[0], "device_"), sensor = numbered(parts[1], "sensor_");
    const int n = numbered(parts[2], kind + "_");
    if (device >= 0 && sensor >= 0 && n >= 0)
      out.push_back({name, "/" + parts[0] + "/" + parts[1], device, sensor, n});
  }
  std::sort(out.begin(), out.end(), [](const StreamTopic& a, const StreamTopic& b) {
    return std::tie(a.device, a.sensor, a.n) < std::tie(b.device, b.sensor, b.n);
  });
  return out;
}

const BagTopic* find_topic(const std::vector<BagTopic>& topics, const std::string& name) {
  for (const BagTopic& t : topics)
    if (t.name == name) return &t;
  return nullptr;
}

std::string topic_list(const std::vector<BagTopic>& topics) {
  std::vector<std::string> names;
  for (const BagTopic& t : topics) names.push_back(t.name + " (" + t.datatype + ")");
  std::sort(names.begin(), names.end());
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "none" : s;
}

struct DepthEntry {
  BagMessage message;
  int64_t stamp_ns = 0;
  double t_s = 0;
  int ir = -1;  ///< index into the IR messages, or -1
};

struct IrEntry {
  BagMessage message;
  int64_t stamp_ns = 0;
};

class BagRecordingSource final : public FrameSource {
 public:
  BagRecordingSource(const std::string& path, const RecordingOptions& options)
      : path_(path), bag_(path) {
    const auto& topics = bag_.topics();
    const auto depth = image_topics(topics, "Depth");
    const auto& salvage = bag_.salvage();
    const std::string cut =
        !salvage ? ""
        : salvage->chunks == 0
            ? "cut short or never closed, so rosbag cannot open it (" + salvage->rosbag_error +
                  "); none of its " + std::to_string(salvage->file_bytes) +
                  " bytes makes a complete chunk (" + salvage->stop + ")"
            : "cut short or never closed, so rosbag cannot open it (" + salvage->rosbag_error +
                  "); read up to byte " + std::to_string(salvage->read_bytes) + " of " +
                  std::to_string(salvage->file_bytes) + ", the end of its last complete chunk (" +
                  count(salvage->chunks, "chunk") + "; then " + salvage->stop + ")";
    if (depth.empty() && salvage)
      fail(path,
           "no complete depth frame before the cut: " + cut +
               (topics.empty() ? "" : "; topics in its complete chunks: " + topic_list(topics)));
    if (depth.empty())
      fail(path, "no depth stream (no topic /device_*/sensor_*/Depth_*/image/data); its topics: " +
                     topic_list(topics));
    const StreamTopic& d = depth.front();
    if (depth.size() > 1)
      warnings_.push_back(path + ": " + std::to_string(depth.size()) +
                          " depth streams; reading the first, " + d.image);
    detail::check_type(*find_topic(topics, d.image), RosType::Image, path);

    CameraInfo cam;
    cam.name = options.camera_name.empty() ? recording_stem(path) : options.camera_name;
    cam.intrinsics = read_intrinsics(d, cut);
    read_depth_units(d);
    read_depth_index(d, cam.intrinsics, cut);
    if (options.load_ir) read_ir(d, cam.intrinsics);
    cameras_.push_back(cam);
    if (salvage)
      warnings_.push_back(path + ": " + cut + ": " + count(frames_.size(), "depth frame") +
                          ", the last at " + seconds(frames_.back().t_s));
  }

  const std::vector<CameraInfo>& cameras() const override { return cameras_; }
  int64_t size_hint() const override { return static_cast<int64_t>(frames_.size()); }
  const std::vector<std::string>& warnings() const override { return warnings_; }

  std::optional<Frame> next() override {
    if (pos_ >= frames_.size()) return std::nullopt;
    const DepthEntry& e = frames_[pos_];
    Frame f;
    f.camera = 0;
    f.index = static_cast<int64_t>(pos_++);
    f.t_s = e.t_s;
    const std::string what = "depth frame " + std::to_string(f.index) + " (" + seconds(e.t_s) + ")";
    const RosImage h = detail::decode_image(bag_.read(e.message), path_, what);
    f.depth.width = static_cast<int>(h.width);
    f.depth.height = static_cast<int>(h.height);
    f.depth.mm.resize(size_t{h.width} * h.height);
    size_t beyond = 0;
    for (uint32_t v = 0; v < h.height; ++v) {
      const uint8_t* row = h.pixels + size_t{v} * h.step;
      uint16_t* out = f.depth.mm.data() + size_t{v} * h.width;
      if (!h.big_endian && to_mm_.empty() && kLittleEndianHost) {  // millimetres as they stand
        std::memcpy(out, row, 2 * size_t{h.width});
        continue;
      }
      for (uint32_t u = 0; u < h.width; ++u) {
        const uint16_t raw = h.big_endian ? uint16_t(row[2 * u] << 8 | row[2 * u + 1])
                                          : uint16_t(row[2 * u + 1] << 8 | row[2 * u]);
        out[u] = to_mm_.empty() ? raw : to_mm_[raw];
        beyond += raw > max_raw_;
      }
    }
    if (beyond > 0 && !warned_range_) {
      warned_range_ = true;
      warnings_.push_back(path_ + ": " + what + ": " + std::to_string(beyond) +
                          " pixels beyond 65535 mm set to 0 (no measurement); depth units " +
                          std::to_string(units_m_) + " m");
    }
    if (e.ir >= 0) f.ir = read_ir_image(ir_[e.ir], what);
    return f;
  }

 private:
  Intrinsics read_intrinsics(const StreamTopic& d, const std::string& cut) {
    const std::string topic =
        d.device_sensor + "/Depth_" + std::to_string(d.n) + "/info/camera_info";
    const BagTopic* t = find_topic(bag_.topics(), topic);
    const auto msgs = t ? bag_.messages(topic) : std::vector<BagMessage>{};
    if (msgs.empty())
      fail(path_, "no camera_info for the depth stream (topic " + topic + ")" +
                      (cut.empty() ? "" : "; " + cut));
    detail::check_type(*t, RosType::CameraInfo, path_);
    return detail::decode_camera_info(bag_.read(msgs.front()), path_, topic);
  }

  void read_depth_units(const StreamTopic& d) {
    const std::string topic = d.device_sensor + "/option/Depth Units/value";
    const BagTopic* t = find_topic(bag_.topics(), topic);
    const auto msgs = t ? bag_.messages(topic) : std::vector<BagMessage>{};
    float units = 0.001f;
    if (msgs.empty()) {
      warnings_.push_back(path_ + ": no depth units (topic " + topic + "); assuming 0.001 m");
    } else {
      detail::check_type(*t, RosType::Float32, path_);
      units = detail::decode_float32(bag_.read(msgs.front()), path_, topic);
      if (!(units > 0) || !std::isfinite(units))
        fail(path_, topic + ": depth units " + std::to_string(units) + " m are not usable");
      for (size_t i = 1; i < msgs.size(); ++i)
        if (detail::decode_float32(bag_.read(msgs[i]), path_, topic) != units) {
          warnings_.push_back(path_ +
                              ": the depth units change during the recording; all "
                              "frames are read with the first, " +
                              std::to_string(units) + " m");
          break;
        }
    }
    units_m_ = units;
    if (units == 0.001f) return;  // millimetres: the values pass unchanged
    to_mm_.resize(65536);
    for (uint32_t raw = 0; raw < 65536; ++raw) {
      const double mm = std::round(raw * static_cast<double>(units) * 1000.0);
      to_mm_[raw] = mm <= 65535 ? static_cast<uint16_t>(mm) : 0;
      if (mm <= 65535) max_raw_ = raw;
    }
  }

  // Reads every depth message's header, checks it and puts the frames in
  // header-stamp order.
  void read_depth_index(const StreamTopic& d, const Intrinsics& in, const std::string& cut) {
    const auto msgs = bag_.messages(d.image);
    if (msgs.empty())
      fail(path_, cut.empty() ? "no depth frame in " + d.image
                              : "no complete depth frame before the cut: " + cut);
    std::vector<DepthEntry> all;
    size_t out_of_order = 0, first_late = 0;
    for (size_t k = 0; k < msgs.size(); ++k) {
      const std::string what =
          "depth message " + std::to_string(k) + " of " + std::to_string(msgs.size());
      const RosImage h = detail::decode_image(bag_.read(msgs[k]), path_, what);
      const std::string at = what + " (" + seconds(h.t_s) + ")";
      if (h.encoding != "mono16" && h.encoding != "16UC1")
        fail(path_, at + ": depth encoding \"" + h.encoding +
                        "\" is not Z16 (expected \"mono16\" or \"16UC1\")");
      if (int(h.width) != in.width || int(h.height) != in.height)
        fail(path_, at + ": image is " + std::to_string(h.width) + "×" + std::to_string(h.height) +
                        " but camera_info says " + std::to_string(in.width) + "×" +
                        std::to_string(in.height));
      if (h.step < 2 * h.width || uint64_t{h.step} * h.height > h.data_len)
        fail(path_, at + ": step " + std::to_string(h.step) + " and " + std::to_string(h.data_len) +
                        " bytes do not hold " + std::to_string(h.width) + "×" +
                        std::to_string(h.height) + " Z16 pixels");
      if (!all.empty() && h.stamp_ns < all.back().stamp_ns && out_of_order++ == 0) first_late = k;
      all.push_back({msgs[k], h.stamp_ns, h.t_s, -1});
    }
    std::stable_sort(all.begin(), all.end(), [](const DepthEntry& a, const DepthEntry& b) {
      return a.stamp_ns < b.stamp_ns;
    });
    if (out_of_order > 0)
      warnings_.push_back(path_ + ": " + count(out_of_order, "depth frame") +
                          " stamped earlier than the frame before in the file (the first: "
                          "message " +
                          std::to_string(first_late) + "); sorted by header stamp");
    size_t dropped = 0;
    double first_dup = 0;
    for (const DepthEntry& e : all) {
      if (!frames_.empty() && e.stamp_ns == frames_.back().stamp_ns) {
        if (dropped++ == 0) first_dup = e.t_s;
        continue;
      }
      frames_.push_back(e);
    }
    if (dropped > 0)
      warnings_.push_back(path_ + ": " + count(dropped, "depth frame") +
                          " dropped: header stamp equal to an earlier frame's "
                          "(the first at " +
                          seconds(first_dup) + ")");
  }

  // Pairs each depth frame with the IR image nearest in time (rule in bag_recording.h).
  void read_ir(const StreamTopic& d, const Intrinsics& in) {
    std::vector<StreamTopic> irs;
    for (const StreamTopic& t : image_topics(bag_.topics(), "Infrared"))
      if (t.device_sensor == d.device_sensor) irs.push_back(t);
    if (irs.empty()) return;
    const StreamTopic& ir = irs.front();
    detail::check_type(*find_topic(bag_.topics(), ir.image), RosType::Image, path_);
    size_t skipped = 0;
    std::string why;
    const auto msgs = bag_.messages(ir.image);
    for (size_t k = 0; k < msgs.size(); ++k) {
      const BagMessage& m = msgs[k];
      const RosImage h = detail::decode_image(
          bag_.read(m), path_, "IR message " + std::to_string(k) + " of " + ir.image);
      const int bits = h.encoding == "mono8" || h.encoding == "8UC1"     ? 8
                       : h.encoding == "mono16" || h.encoding == "16UC1" ? 16
                                                                         : 0;
      const bool fits = int(h.width) == in.width && int(h.height) == in.height &&
                        h.step >= h.width * (bits / 8) && uint64_t{h.step} * h.height <= h.data_len;
      if (bits == 0 || !fits) {
        if (skipped++ == 0)
          why = bits == 0 ? "encoding \"" + h.encoding + "\""
                          : std::to_string(h.width) + "×" + std::to_string(h.height);
        continue;
      }
      ir_.push_back({m, h.stamp_ns});
    }
    if (skipped > 0)
      warnings_.push_back(path_ + ": " + count(skipped, "IR image") + " of " + ir.image +
                          " not attached (the first: " + why + "; expected mono8/mono16 at " +
                          std::to_string(in.width) + "×" + std::to_string(in.height) + ")");
    std::stable_sort(ir_.begin(), ir_.end(),
                     [](const IrEntry& a, const IrEntry& b) { return a.stamp_ns < b.stamp_ns; });
    if (ir_.empty()) return;
    std::vector<int64_t> gaps;
    for (size_t i = 1; i < frames_.size(); ++i)
      gaps.push_back(frames_[i].stamp_ns - frames_[i - 1].stamp_ns);
    int64_t half = std::numeric_limits<int64_t>::max();
    if (!gaps.empty()) {
      std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
      half = gaps[gaps.size() / 2] / 2;
    }
    for (DepthEntry& f : frames_) {
      const auto it = std::lower_bound(ir_.begin(), ir_.end(), f.stamp_ns,
                                       [](const IrEntry& e, int64_t t) { return e.stamp_ns < t; });
      int best = -1;
      int64_t best_gap = 0;
      if (it != ir_.begin())
        best = int(it - ir_.begin()) - 1, best_gap = f.stamp_ns - (it - 1)->stamp_ns;
      if (it != ir_.end() && (best < 0 || it->stamp_ns - f.stamp_ns < best_gap))
        best = int(it - ir_.begin()), best_gap = it->stamp_ns - f.stamp_ns;
      if (best >= 0 && best_gap <= half) f.ir = best;
    }
  }

  GreyImage read_ir_image(const IrEntry& e, const std::string& what) {
    const RosImage h = detail::decode_image(bag_.read(e.message), path_, "IR of " + what);
    GreyImage g;
    g.width = static_cast<int>(h.width);
    g.height = static_cast<int>(h.height);
    g.bits = h.encoding == "mono8" || h.encoding == "8UC1" ? 8 : 16;
    g.values.resize(size_t{h.width} * h.height);
    for (uint32_t v = 0; v < h.height; ++v) {
      const uint8_t* row = h.pixels + size_t{v} * h.step;
      uint16_t* out = g.values.data() + size_t{v} * h.width;
      for (uint32_t u = 0; u < h.width; ++u)
        out[u] = g.bits == 8    ? row[u]
                 : h.big_endian ? uint16_t(row[2 * u] << 8 | row[2 * u + 1])
                                : uint16_t(row[2 * u + 1] << 8 | row[2 * u]);
    }
    return g;
  }

  std::string path_;
  BagMessages bag_;
  std::vector<CameraInfo> cameras_;
  std::vector<std::string> warnings_;
  std::vector<DepthEntry> frames_;
  std::vector<IrEntry> ir_;
  float units_m_ = 0.001f;
  std::vector<uint16_t> to_mm_;  ///< raw → mm when the units are not 0.001 m
  uint32_t max_raw_ = 65535;     ///< largest raw value that fits in uint16 mm
  bool warned_range_ = false;
  size_t pos_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_bag_recording(const std::string& path,
                                                const RecordingOptions& options) {
  return std::make_unique<BagRecordingSource>(path, options);
}

}  // namespace breathcam
