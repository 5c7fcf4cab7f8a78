#include "io/session.h"

#include <filesystem>
#include <set>

#include "io/camera_file.h"
#include "io/detail/json_formats.h"

namespace fs = std::filesystem;

namespace breathcam {

namespace {

std::vector<IndexEntry> read_checked_index(const fs::path& cam_dir, const std::string& name) {
  const fs::path index = cam_dir / name;
  auto entries = read_frame_index(index.string());
  for (const auto& e : entries) {
    const fs::path file = cam_dir / e.path;
    if (!fs::is_regular_file(file))
      fail(index.string() + ":" + std::to_string(e.line),
           "frame file " + file.string() + " does not exist");
  }
  return entries;
}

}  // namespace

void write_roi(const std::string& path, const Roi& r) {
  detail::write_json_file(path, detail::json{{"min", {r.min.x(), r.min.y(), r.min.z()}},
                                             {"max", {r.max.x(), r.max.y(), r.max.z()}}});
}

Reference read_reference(const std::string& path) {
  const auto j = detail::read_json_file(path);
  Reference r;
  r.vt_ml = detail::get_number(j, "vt_ml", path);
  r.rr_bpm = detail::get_number(j, "rr_bpm", path);
  r.it_s = detail::get_number(j, "it_s", path);
  return r;
}

void write_reference(const std::string& path, const Reference& r) {
  detail::write_json_file(path,
                          detail::json{{"vt_ml", r.vt_ml}, {"rr_bpm", r.rr_bpm}, {"it_s", r.it_s}});
}

Session open_session(const std::string& dir) {
  if (!fs::is_directory(dir))
    fail(dir, "not a session directory (it does not exist or is not a folder)");
  const std::string sj = (fs::path(dir) / "session.json").string();
  if (!fs::exists(sj)) fail(dir, "not a session directory: session.json is missing");
  const auto j = detail::read_json_file(sj);
  detail::check_format(j, "breathcam-session", 1, sj);

  Session s;
  s.path = dir;
  if (!j.contains("cameras") || !j["cameras"].is_array())
    fail(sj, "missing field 'cameras' (an array of camera folder names)");
  if (j["cameras"].empty()) fail(sj, "field 'cameras' is empty; a session has at least one camera");
  std::set<std::string> seen;
  for (size_t i = 0; i < j["cameras"].size(); ++i) {
    const auto& c = j["cameras"][i];
    if (!c.is_string() || c.get<std::string>().empty())
      fail(sj, "field 'cameras[" + std::to_string(i) + "]' must be a folder name");
    const std::string name = c.get<std::string>();
    if (!seen.insert(name).second) fail(sj, "camera \"" + name + "\" is listed twice in 'cameras'");
    const fs::path cam_dir = fs::path(dir) / name;
    if (!fs::is_directory(cam_dir))
      fail(sj, "camera \"" + name + "\" is listed in 'cameras' but folder " + cam_dir.string() +
                   " does not exist");
    SessionCamera cam;
    cam.name = name;
    cam.folder = cam_dir.string();
    const fs::path intr = cam_dir / "intrinsic.json";
    if (!fs::exists(intr))
      fail(intr.string(), "missing (every camera folder needs its intrinsics)");
    cam.intrinsics = read_intrinsics(intr.string());
    if (!fs::exists(cam_dir / "depth.txt"))
      fail((cam_dir / "depth.txt").string(), "missing (every camera folder needs a depth index)");
    cam.depth = read_checked_index(cam_dir, "depth.txt");
    if (cam.depth.empty()) fail((cam_dir / "depth.txt").string(), "lists no frames");
    if (fs::exists(cam_dir / "ir.txt")) cam.ir = read_checked_index(cam_dir, "ir.txt");
    if (fs::exists(cam_dir / "color.txt")) cam.color = read_checked_index(cam_dir, "color.txt");
    s.cameras.push_back(std::move(cam));
  }
  if (j.contains("roi") && !j["roi"].is_null()) {
    const auto& r = detail::get_object(j, "roi", sj);
    const auto mn = detail::get_numbers(r, "min", sj, 3, "roi.");
    const auto mx = detail::get_numbers(r, "max", sj, 3, "roi.");
    Roi roi;
    roi.min = {mn[0], mn[1], mn[2]};
    roi.max = {mx[0], mx[1], mx[2]};
    if (!(roi.min.array() < roi.max.array()).all())
      fail(sj, "field 'roi' must have min < max on every axis");
    s.roi = roi;
  }
  if (j.contains("notes") && j["notes"].is_string()) s.notes = j["notes"].get<std::string>();
  const fs::path ref = fs::path(dir) / "reference.json";
  if (fs::exists(ref)) s.reference = read_reference(ref.string());
  return s;
}

}  // namespace breathcam
