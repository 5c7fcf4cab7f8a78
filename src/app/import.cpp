// breathcam import: vendors' recordings (one per camera) written as a spec §3
// session, so that they can be archived and shared in the open format.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "app/partial_folder.h"
#include "app/recording_flags.h"
#include "io/error.h"
#include "io/recording_session.h"
#include "io/session_writer.h"

namespace fs = std::filesystem;

namespace breathcam::app {

namespace {

struct ImportArgs {
  std::vector<std::string> recordings;
  std::string out;
  RecordingFlags flags;
  bool no_ir = false;
  bool force = false;
};

void run(const ImportArgs& a) {
  PartialFolder out(a.out, a.force);  // no partial session left behind
  RecordingSessionOptions o = recording_options(a.flags);
  o.load_ir = !a.no_ir;
  std::unique_ptr<FrameSource> source = open_recordings(a.recordings, o);

  std::vector<std::string> names;
  std::vector<Intrinsics> intrinsics;
  for (const CameraInfo& c : source->cameras()) {
    names.push_back(c.name);
    intrinsics.push_back(c.intrinsics);
  }
  SessionWriterOptions wo;
  wo.notes = "imported by breathcam import from";
  for (const std::string& r : a.recordings) wo.notes += " " + fs::path(r).filename().string();
  SessionWriter writer(out.path(), names, intrinsics, wo);
  const int64_t total = source->size_hint();
  std::vector<int64_t> written(names.size(), 0);
  int64_t n = 0;
  auto last = std::chrono::steady_clock::now();
  while (auto f = source->next()) {
    const int64_t k = written[f->camera]++;
    writer.add_depth(f->camera, k, f->t_s, f->depth);
    if (f->ir) writer.add_ir(f->camera, k, f->t_s, *f->ir);
    ++n;
    const auto now = std::chrono::steady_clock::now();
    if (now - last > std::chrono::seconds(2)) {
      last = now;
      if (total > 0)
        std::fprintf(stderr, "import: %lld of %lld frames (%.0f %%)\n", static_cast<long long>(n),
                     static_cast<long long>(total), 100.0 * n / total);
      else
        std::fprintf(stderr, "import: %lld frames\n", static_cast<long long>(n));
    }
  }
  writer.finish();
  for (const std::string& w : source->warnings())
    std::fprintf(stderr, "import: warning: %s\n", w.c_str());
  out.commit();
  std::printf("wrote %s: %zu camera%s, %lld frames (", a.out.c_str(), names.size(),
              names.size() == 1 ? "" : "s", static_cast<long long>(n));
  for (size_t c = 0; c < names.size(); ++c)
    std::printf("%s%s %lld", c ? ", " : "", names[c].c_str(), static_cast<long long>(written[c]));
  std::printf(")\n");
}

}  // namespace

void add_import_command(CLI::App& app) {
  auto a = std::make_shared<ImportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "import",
      "Write vendors' recordings (Azure Kinect / Orbbec Femto .mkv, RealSense .bag), one per "
      "camera, as a breathcam session folder");
  cmd->add_option("recordings", a->recordings, "Recording files, one per camera")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", a->out, "Session folder to write")->required();
  add_recording_flags(cmd, a->flags);
  cmd->add_flag("--no-ir", a->no_ir, "Leave the IR images out");
  cmd->add_flag("--force", a->force, "Replace the output folder if it exists");
  cmd->callback([a] { run(*a); });
}

}  // namespace breathcam::app
