// breathcam inspect: what a recording holds, at a glance, and whether it reads cleanly.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "io/error.h"
#include "io/frame_source.h"
#include "io/png.h"
#include "io/session.h"

namespace fs = std::filesystem;

namespace breathcam::app {

namespace {

struct InspectArgs {
  std::string path;
  bool all_frames = false;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

void inspect_session(const std::string& dir, bool all_frames) {
  const Session s = open_session(dir);
  std::printf("%s: %zu camera%s%s%s\n", dir.c_str(), s.cameras.size(),
              s.cameras.size() == 1 ? "" : "s", s.notes.empty() ? "" : " — ", s.notes.c_str());
  if (s.reference)
    std::printf("  reference: Vt %.1f mL, RR %.1f /min, IT %.2f s\n", s.reference->vt_ml,
                s.reference->rr_bpm, s.reference->it_s);
  if (s.roi)
    std::printf("  roi: x %.3f…%.3f, y %.3f…%.3f, z %.3f…%.3f m\n", s.roi->min.x(), s.roi->max.x(),
                s.roi->min.y(), s.roi->max.y(), s.roi->min.z(), s.roi->max.z());
  else
    std::printf("  roi: none (found automatically when processed)\n");
  std::printf("  %-6s %-9s %-15s %7s %17s %8s %6s %5s %9s %s\n", "camera", "size", "fx/fy",
              "frames", "span_s", "rate_hz", "gaps", "ir", "valid_px", "depth_mm");
  for (const SessionCamera& c : s.cameras) {
    std::vector<double> dt;
    for (size_t i = 1; i < c.depth.size(); ++i) dt.push_back(c.depth[i].t_s - c.depth[i - 1].t_s);
    const double step = median(dt);
    int gaps = 0;
    for (double d : dt) gaps += d > 1.5 * step;
    const double span = c.depth.back().t_s - c.depth.front().t_s;
    const double rate = span > 0 ? (c.depth.size() - 1) / span : 0;
    // Decode the first frame (or all) to check the images themselves.
    const size_t n_check = all_frames ? c.depth.size() : 1;
    double valid = 0;
    uint16_t lo = 65535, hi = 0;
    for (size_t i = 0; i < n_check; ++i) {
      const DepthImage d = read_depth_png((fs::path(c.folder) / c.depth[i].path).string(),
                                          c.intrinsics.width, c.intrinsics.height);
      size_t nz = 0;
      for (uint16_t z : d.mm)
        if (z) {
          ++nz;
          lo = std::min(lo, z);
          hi = std::max(hi, z);
        }
      valid += static_cast<double>(nz) / d.mm.size() / n_check;
    }
    char size[32], f[32], spanbuf[40];
    std::snprintf(size, sizeof size, "%d×%d", c.intrinsics.width, c.intrinsics.height);
    std::snprintf(f, sizeof f, "%.1f/%.1f", c.intrinsics.fx, c.intrinsics.fy);
    std::snprintf(spanbuf, sizeof spanbuf, "%.3f–%.3f", c.depth.front().t_s, c.depth.back().t_s);
    std::printf("  %-6s %-9s %-15s %7zu %17s %8.2f %6d %5s %8.1f%% %u–%u\n", c.name.c_str(), size,
                f, c.depth.size(), spanbuf, rate, gaps, c.ir.empty() ? "no" : "yes", 100 * valid,
                lo, hi);
  }
  if (all_frames) std::printf("  all frames decode cleanly\n");
}

void run(const InspectArgs& a) {
  if (fs::exists(fs::path(a.path) / "session.json")) {
    inspect_session(a.path, a.all_frames);
    return;
  }
  // A folder of sessions, as `simulate` writes.
  std::vector<std::string> dirs;
  if (fs::is_directory(a.path))
    for (const auto& e : fs::directory_iterator(a.path))
      if (e.is_directory() && fs::exists(e.path() / "session.json"))
        dirs.push_back(e.path().string());
  if (dirs.empty()) throw Error(a.path + ": no session.json here or in its sub-folders");
  std::sort(dirs.begin(), dirs.end());
  for (const auto& d : dirs) inspect_session(d, a.all_frames);
}

}  // namespace

void add_inspect_command(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "inspect", "Summarise a session (or a folder of sessions) and check that it reads");
  cmd->add_option("path", args->path, "Session directory, or a folder of them")->required();
  cmd->add_flag("--all-frames", args->all_frames, "Decode every depth frame, not just the first");
  cmd->callback([args] { run(*args); });
}

}  // namespace breathcam::app
