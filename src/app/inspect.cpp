// breathcam inspect: what a recording holds, at a glance, and whether it reads cleanly.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "app/frame_input.h"
#include "io/detail/median.h"
#include "io/error.h"
#include "io/frame_source.h"
#include "io/png.h"
#include "io/session.h"

namespace fs = std::filesystem;

namespace breathcam::app {

namespace {

struct InspectArgs {
  std::vector<std::string> inputs;
  RecordingFlags recording;
  bool all_frames = false;
};

// Width of the camera column: the longest name.
int name_width(const std::vector<std::string>& names) {
  size_t w = 6;
  for (const std::string& n : names) w = std::max(w, n.size());
  return static_cast<int>(w);
}

void print_header(int nw) {
  std::printf("  %-*s %-9s %-15s %7s %17s %8s %6s %5s %9s %s\n", nw, "camera", "size", "fx/fy",
              "frames", "span_s", "rate_hz", "gaps", "ir", "valid_px", "depth_mm");
}

// The depth images checked of one camera: the mean share of valid pixels and their range.
struct DepthCheck {
  double valid_sum = 0;
  int64_t frames = 0;
  uint16_t lo = 65535, hi = 0;
  void add(const DepthImage& d) {
    size_t nz = 0;
    for (uint16_t z : d.mm)
      if (z) {
        ++nz;
        lo = std::min(lo, z);
        hi = std::max(hi, z);
      }
    valid_sum += d.mm.empty() ? 0 : static_cast<double>(nz) / d.mm.size();
    ++frames;
  }
  double valid() const { return frames ? valid_sum / frames : 0; }
};

// One camera: frame times t (s, increasing) and what the frames checked hold.
void print_row(int nw, const std::string& name, const Intrinsics& in, const std::vector<double>& t,
               bool ir, const DepthCheck& d) {
  std::vector<double> dt;
  for (size_t i = 1; i < t.size(); ++i) dt.push_back(t[i] - t[i - 1]);
  const double step = detail::median(dt);
  int gaps = 0;
  for (double d : dt) gaps += d > 1.5 * step;
  const double span = t.empty() ? 0 : t.back() - t.front();
  const double rate = span > 0 ? (t.size() - 1) / span : 0;
  char size[32], f[32], spanbuf[40];
  std::snprintf(size, sizeof size, "%d×%d", in.width, in.height);
  std::snprintf(f, sizeof f, "%.1f/%.1f", in.fx, in.fy);
  std::snprintf(spanbuf, sizeof spanbuf, "%.3f–%.3f", t.empty() ? 0 : t.front(),
                t.empty() ? 0 : t.back());
  std::printf("  %-*s %-9s %-15s %7zu %17s %8.2f %6d %5s %8.1f%% %u–%u\n", nw, name.c_str(), size,
              f, t.size(), spanbuf, rate, gaps, ir ? "yes" : "no", 100 * d.valid(), d.lo, d.hi);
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
  std::vector<std::string> names;
  for (const SessionCamera& c : s.cameras) names.push_back(c.name);
  const int nw = name_width(names);
  print_header(nw);
  for (const SessionCamera& c : s.cameras) {
    // Decode the first frame (or all) to check the images themselves.
    const size_t n_check = all_frames ? c.depth.size() : 1;
    DepthCheck check;
    for (size_t i = 0; i < n_check; ++i)
      check.add(read_depth_png((fs::path(c.folder) / c.depth[i].path).string(), c.intrinsics.width,
                               c.intrinsics.height));
    std::vector<double> t;
    for (const auto& e : c.depth) t.push_back(e.t_s);
    print_row(nw, c.name, c.intrinsics, t, !c.ir.empty(), check);
  }
  if (all_frames) std::printf("  all frames decode cleanly\n");
}

// Recordings: every frame is read (that is how their times are known); the
// depth values of the first frame of each camera, or of all with --all-frames.
void inspect_recordings(const FrameInput& in, bool all_frames) {
  std::printf("%s: %zu camera%s (recordings)\n", in.label.c_str(), in.cameras.size(),
              in.cameras.size() == 1 ? "" : "s");
  const size_t nc = in.cameras.size();
  std::vector<std::vector<double>> times(nc);
  std::vector<bool> ir(nc, false);
  std::vector<DepthCheck> checks(nc);
  const std::unique_ptr<FrameSource> src = open_frames(in);
  while (auto f = src->next()) {
    const size_t c = f->camera;
    times[c].push_back(f->t_s);
    ir[c] = ir[c] || f->ir.has_value();
    if (all_frames || checks[c].frames == 0) checks[c].add(f->depth);
  }
  std::vector<std::string> names;
  for (const CameraInfo& c : in.cameras) names.push_back(c.name);
  const int nw = name_width(names);
  print_header(nw);
  for (size_t c = 0; c < nc; ++c) {
    const CameraInfo& cam = in.cameras[c];
    print_row(nw, cam.name, cam.intrinsics, times[c], ir[c], checks[c]);
  }
  for (const std::string& w : src->warnings()) std::printf("  warning: %s\n", w.c_str());
  if (all_frames) std::printf("  all frames decode cleanly\n");
}

void run(const InspectArgs& a) {
  const std::string& first = a.inputs.front();
  if (!fs::exists(first)) throw Error(first + ": not found (no session.json, no recording)");
  if (a.inputs.size() > 1 || is_frame_input_dir(first) || !fs::is_directory(first)) {
    const FrameInput in = open_frame_input(a.inputs, a.recording, "inspect", {true, false});
    if (in.session)
      inspect_session(first, a.all_frames);
    else
      inspect_recordings(in, a.all_frames);
    return;
  }
  // A folder of sessions (or of recording folders), as `simulate` writes.
  std::vector<std::string> dirs;
  for (const auto& e : fs::directory_iterator(first))
    if (e.is_directory() && is_frame_input_dir(e.path().string()))
      dirs.push_back(e.path().string());
  if (dirs.empty())
    throw Error(first + ": no session.json or recordings here or in its sub-folders");
  std::sort(dirs.begin(), dirs.end());
  for (const auto& d : dirs) {
    const FrameInput in = open_frame_input({d}, a.recording, "inspect", {true, false});
    if (in.session)
      inspect_session(d, a.all_frames);
    else
      inspect_recordings(in, a.all_frames);
  }
}

}  // namespace

void add_inspect_command(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "inspect",
      "Summarise a session or recordings (or a folder of sessions) and check that they read");
  cmd->add_option("input", args->inputs,
                  "Session folder, recordings (.mkv, .bag; one per camera), a folder of "
                  "recordings, or a folder of sessions")
      ->required();
  add_recording_flags(cmd, args->recording);
  cmd->add_flag("--all-frames", args->all_frames, "Decode every depth frame, not just the first");
  cmd->callback([args] { run(*args); });
}

}  // namespace breathcam::app
