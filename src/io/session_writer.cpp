#include "io/session_writer.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "io/camera_file.h"
#include "io/detail/json_util.h"
#include "io/png.h"

namespace fs = std::filesystem;

namespace breathcam {

namespace {
std::string frame_name(const char* kind, int64_t n) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s/%06lld.png", kind, static_cast<long long>(n));
  return buf;
}

void sort_by_time(std::vector<IndexEntry>& e) {
  std::sort(e.begin(), e.end(),
            [](const IndexEntry& a, const IndexEntry& b) { return a.t_s < b.t_s; });
}
}  // namespace

SessionWriter::SessionWriter(std::string dir, std::vector<std::string> camera_names,
                             std::vector<Intrinsics> intrinsics, SessionWriterOptions options)
    : dir_(std::move(dir)),
      names_(std::move(camera_names)),
      intrinsics_(std::move(intrinsics)),
      options_(std::move(options)),
      streams_(names_.size()) {
  if (names_.empty() || names_.size() != intrinsics_.size())
    fail(dir_, "a session needs at least one camera, each with intrinsics");
  std::error_code ec;
  for (size_t i = 0; i < names_.size(); ++i) {
    const fs::path cam = fs::path(dir_) / names_[i];
    fs::create_directories(cam / "depth", ec);
    if (ec) fail(cam.string(), "cannot create folder: " + ec.message());
    write_intrinsics((cam / "intrinsic.json").string(), intrinsics_[i]);
  }
}

SessionWriter::~SessionWriter() = default;

void SessionWriter::add_depth(int camera, int64_t frame, double t_s, const DepthImage& depth) {
  if (camera < 0 || camera >= static_cast<int>(names_.size()))
    fail(dir_, "no camera " + std::to_string(camera));
  const std::string rel = frame_name("depth", frame);
  write_depth_png((fs::path(dir_) / names_[camera] / rel).string(), depth,
                  options_.png_compression);
  std::lock_guard<std::mutex> lock(mutex_);
  streams_[camera].depth.push_back({t_s, rel, 0});
}

void SessionWriter::add_ir(int camera, int64_t frame, double t_s, const GreyImage& ir) {
  if (camera < 0 || camera >= static_cast<int>(names_.size()))
    fail(dir_, "no camera " + std::to_string(camera));
  const fs::path cam = fs::path(dir_) / names_[camera];
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (streams_[camera].ir.empty()) fs::create_directories(cam / "ir");
  }
  const std::string rel = frame_name("ir", frame);
  write_grey_png((cam / rel).string(), ir, options_.png_compression);
  std::lock_guard<std::mutex> lock(mutex_);
  streams_[camera].ir.push_back({t_s, rel, 0});
}

void SessionWriter::finish() {
  if (finished_) return;
  for (size_t i = 0; i < names_.size(); ++i) {
    const fs::path cam = fs::path(dir_) / names_[i];
    sort_by_time(streams_[i].depth);
    sort_by_time(streams_[i].ir);
    write_frame_index((cam / "depth.txt").string(), streams_[i].depth,
                      "depth frames of " + names_[i]);
    if (!streams_[i].ir.empty())
      write_frame_index((cam / "ir.txt").string(), streams_[i].ir, "IR frames of " + names_[i]);
  }
  detail::json j{{"format", "breathcam-session"}, {"version", 1}, {"cameras", names_}};
  if (options_.roi) {
    const auto& r = *options_.roi;
    j["roi"] = {{"min", {r.min.x(), r.min.y(), r.min.z()}},
                {"max", {r.max.x(), r.max.y(), r.max.z()}}};
  }
  j["notes"] = options_.notes;
  detail::write_json_file((fs::path(dir_) / "session.json").string(), j);
  finished_ = true;
}

}  // namespace breathcam
