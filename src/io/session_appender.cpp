#include "io/session_appender.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>

#include "io/camera_file.h"
#include "io/detail/atomic_write.h"
#include "io/detail/json_util.h"
#include "io/error.h"
#include "io/frame_index.h"
#include "io/png.h"

namespace fs = std::filesystem;

namespace breathcam {

// An index file open for appending: each line goes out in one write(2), and
// a write that fails is cut off again, so the file never ends in half a line.
struct SessionAppender::Index {
  std::string path;
  int fd = -1;
  off_t size = 0;
  int64_t frames = 0, next_number = 0;  // lines listed; the next file number
  std::optional<double> last_t;

  ~Index() {
    if (fd >= 0) ::close(fd);
  }
  void open(const std::string& header) {
    const bool fresh = !fs::exists(path);
    fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) fail(path, std::string("cannot open for appending: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0) fail(path, std::string("cannot stat: ") + std::strerror(errno));
    size = st.st_size;
    if (fresh) append("# " + header + "\n# timestamp path\n");
  }
  void append(const std::string& text) {
    size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      done += static_cast<size_t>(n);
    }
    if (done == text.size()) {
      size += static_cast<off_t>(done);
      return;
    }
    const int e = errno;
    if (::ftruncate(fd, size) != 0)  // short of I/O errors, cannot happen on a local disk
      fail(path, std::string("cannot append (") + std::strerror(e) +
                     ") nor cut the partial line off again: " + std::strerror(errno));
    fail(path, std::string("cannot append: ") + std::strerror(e));
  }
};

struct SessionAppender::Camera {
  std::string name, folder;
  Index depth, ir;
};

namespace {

// The number in a frame file's name ("depth/000041.png" → 41), or −1.
int64_t frame_number(const std::string& rel) {
  const size_t slash = rel.find_last_of('/');
  const std::string stem = fs::path(rel.substr(slash == std::string::npos ? 0 : slash + 1)).stem();
  if (stem.empty() || stem.size() > 15 || stem.find_first_not_of("0123456789") != std::string::npos)
    return -1;
  return std::stoll(stem);
}

bool same_intrinsics(const Intrinsics& a, const Intrinsics& b) {
  auto close = [](double x, double y) { return std::abs(x - y) <= 1e-9 * (1 + std::abs(x)); };
  if (a.width != b.width || a.height != b.height || !close(a.fx, b.fx) || !close(a.fy, b.fy) ||
      !close(a.cx, b.cx) || !close(a.cy, b.cy))
    return false;
  const std::vector<double> none;
  const auto& da = a.distortion ? *a.distortion : none;
  const auto& db = b.distortion ? *b.distortion : none;
  if (da.size() != db.size()) return false;
  for (size_t i = 0; i < da.size(); ++i)
    if (!close(da[i], db[i])) return false;
  return true;
}

void check_cameras(const std::string& dir, const std::vector<std::string>& names,
                   const std::vector<Intrinsics>& intrinsics) {
  if (names.empty() || names.size() != intrinsics.size())
    fail(dir, "a session needs at least one camera, each with intrinsics");
}

}  // namespace

SessionAppender::SessionAppender(std::string dir, int png_compression)
    : dir_(std::move(dir)), png_compression_(png_compression) {}

SessionAppender::~SessionAppender() = default;

std::unique_ptr<SessionAppender> SessionAppender::create(const std::string& dir,
                                                         const std::vector<std::string>& names,
                                                         const std::vector<Intrinsics>& intrinsics,
                                                         const SessionAppenderOptions& o) {
  check_cameras(dir, names, intrinsics);
  std::error_code ec;
  if (fs::exists(dir) && !(fs::is_directory(dir) && fs::is_empty(dir)))
    fail(dir, "exists and is not an empty folder (continue it with --resume, or replace it)");
  std::unique_ptr<SessionAppender> a(new SessionAppender(dir, o.png_compression));
  for (size_t i = 0; i < names.size(); ++i) {
    auto c = std::make_unique<Camera>();
    c->name = names[i];
    c->folder = (fs::path(dir) / names[i]).string();
    fs::create_directories(fs::path(c->folder) / "depth", ec);
    if (ec) fail(c->folder, "cannot create folder: " + ec.message());
    write_intrinsics((fs::path(c->folder) / "intrinsic.json").string(), intrinsics[i]);
    c->depth.path = (fs::path(c->folder) / "depth.txt").string();
    c->depth.open("depth frames of " + names[i]);
    c->ir.path = (fs::path(c->folder) / "ir.txt").string();
    a->cameras_.push_back(std::move(c));
  }
  detail::json j{{"format", "breathcam-session"}, {"version", 1}, {"cameras", names}};
  if (o.roi)
    j["roi"] = {{"min", {o.roi->min.x(), o.roi->min.y(), o.roi->min.z()}},
                {"max", {o.roi->max.x(), o.roi->max.y(), o.roi->max.z()}}};
  j["notes"] = o.notes;
  // Last: a folder with session.json is a session (whose indexes exist).
  detail::write_json_file((fs::path(dir) / "session.json").string(), j);
  return a;
}

std::unique_ptr<SessionAppender> SessionAppender::resume(const std::string& dir,
                                                         const std::vector<std::string>& names,
                                                         const std::vector<Intrinsics>& intrinsics,
                                                         const SessionAppenderOptions& o) {
  check_cameras(dir, names, intrinsics);
  const std::string sj = (fs::path(dir) / "session.json").string();
  if (!fs::exists(sj)) fail(dir, "cannot resume: not a session (no session.json)");
  detail::json j = detail::read_json_file(sj);
  detail::check_format(j, "breathcam-session", 1, sj);
  std::vector<std::string> listed;
  if (j.contains("cameras") && j["cameras"].is_array())
    for (const auto& c : j["cameras"])
      if (c.is_string()) listed.push_back(c.get<std::string>());
  auto joined = [](const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  if (listed != names)
    fail(sj, "cannot resume: the session's cameras are " + joined(listed) + ", the sources' are " +
                 joined(names));
  std::unique_ptr<SessionAppender> a(new SessionAppender(dir, o.png_compression));
  for (size_t i = 0; i < names.size(); ++i) {
    auto c = std::make_unique<Camera>();
    c->name = names[i];
    c->folder = (fs::path(dir) / names[i]).string();
    const std::string intr = (fs::path(c->folder) / "intrinsic.json").string();
    if (!same_intrinsics(read_intrinsics(intr), intrinsics[i]))
      fail(intr, "cannot resume: " + names[i] + "'s intrinsics differ from its source's");
    // A killed writer's temporary files (atomic_write: NAME.tmp.PID).
    for (const char* kind : {"depth", "ir"}) {
      std::error_code ec;
      const fs::path folder = fs::path(c->folder) / kind;
      if (!fs::is_directory(folder, ec)) continue;
      for (const auto& f : fs::directory_iterator(folder, ec))
        if (f.path().filename().string().find(".tmp.") != std::string::npos)
          fs::remove(f.path(), ec);
    }
    for (Index* x : {&c->depth, &c->ir}) {
      x->path = (fs::path(c->folder) / (x == &c->depth ? "depth.txt" : "ir.txt")).string();
      if (!fs::exists(x->path)) continue;
      const std::vector<IndexEntry> e = read_frame_index(x->path);
      x->frames = static_cast<int64_t>(e.size());
      for (const IndexEntry& f : e)
        x->next_number = std::max({x->next_number, frame_number(f.path) + 1, x->frames});
      if (!e.empty()) x->last_t = e.back().t_s;
      x->open("");
    }
    if (c->depth.fd < 0) c->depth.open("depth frames of " + names[i]);
    a->cameras_.push_back(std::move(c));
  }
  if (!o.notes.empty()) {
    std::string before;
    if (j.contains("notes") && j["notes"].is_string()) before = j["notes"].get<std::string>();
    j["notes"] = before.empty() ? o.notes : before + "; " + o.notes;
    detail::write_json_file(sj, j);
  }
  return a;
}

std::optional<double> SessionAppender::accepted_time(int camera, bool ir, double t_s) const {
  if (camera < 0 || camera >= static_cast<int>(cameras_.size()))
    fail(dir_, "no camera " + std::to_string(camera));
  const Camera& c = *cameras_[camera];
  const Index& x = ir ? c.ir : c.depth;
  // The time as the index will hold it (nine decimals), after the last one.
  char stamp[64];
  std::snprintf(stamp, sizeof stamp, "%.9f", t_s);
  const double t = std::strtod(stamp, nullptr);
  if (!std::isfinite(t) || (x.last_t && !(t > *x.last_t))) return std::nullopt;
  return t;
}

void SessionAppender::add(int camera, bool ir, double t_s, const std::string& png) {
  Camera& c = *cameras_[camera];
  Index& x = ir ? c.ir : c.depth;
  if (x.fd < 0) {
    std::error_code ec;
    fs::create_directories(fs::path(c.folder) / "ir", ec);
    if (ec) fail(c.folder, "cannot create folder ir: " + ec.message());
    x.open("IR frames of " + c.name);
  }
  char rel[64];
  std::snprintf(rel, sizeof rel, "%s/%06lld.png", ir ? "ir" : "depth",
                static_cast<long long>(x.next_number));
  detail::atomic_write((fs::path(c.folder) / rel).string(), png);
  char line[128];
  std::snprintf(line, sizeof line, "%.9f %s\n", t_s, rel);
  x.append(line);
  ++x.frames;
  ++x.next_number;
  x.last_t = t_s;
}

bool SessionAppender::add_depth(int camera, double t_s, const DepthImage& depth) {
  const std::optional<double> t = accepted_time(camera, false, t_s);
  if (!t) return false;
  add(camera, false, *t, depth_png_bytes(depth, png_compression_));
  return true;
}

bool SessionAppender::add_ir(int camera, double t_s, const GreyImage& ir) {
  const std::optional<double> t = accepted_time(camera, true, t_s);
  if (!t) return false;
  add(camera, true, *t, grey_png_bytes(ir, png_compression_));
  return true;
}

int64_t SessionAppender::depth_frames(int camera) const {
  return cameras_.at(camera)->depth.frames;
}

std::optional<double> SessionAppender::last_depth_time(int camera) const {
  return cameras_.at(camera)->depth.last_t;
}

}  // namespace breathcam
