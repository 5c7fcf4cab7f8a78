// breathcam record: the frames that capture agents send (docs/network.md),
// written as a spec §3 session as they arrive.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "app/partial_folder.h"
#include "app/stop_signal.h"
#include "io/error.h"
#include "io/session_writer.h"
#include "net/network_source.h"

namespace fs = std::filesystem;

namespace breathcam::app {

namespace {

struct RecordArgs {
  std::vector<std::string> subscribe;
  std::string out;
  int cameras = 0;  // 0: one per --subscribe
  double duration_s = 0;
  double wait_s = 30;
  double idle_stop_s = 0;
  bool force = false;
  std::string clock = "server";
};

void run(const RecordArgs& a) {
  catch_stop_signals();
  PartialFolder out(a.out, a.force);  // moved into place when complete
  net::NetworkSourceOptions no;
  no.cameras = a.cameras;
  no.wait_s = a.wait_s;
  no.idle_end_s = a.idle_stop_s;
  no.duration_s = a.duration_s;
  no.stop = stop_requested;
  no.server_clock = a.clock == "server";
  std::fprintf(stderr, "record: waiting for every camera's first frame on %zu endpoint%s…\n",
               a.subscribe.size(), a.subscribe.size() == 1 ? "" : "s");
  const std::unique_ptr<FrameSource> source = net::open_network_source(a.subscribe, no);
  std::vector<std::string> names;
  std::vector<Intrinsics> intrinsics;
  for (const CameraInfo& c : source->cameras()) {
    names.push_back(c.name);
    intrinsics.push_back(c.intrinsics);
    std::fprintf(stderr, "record: %s (%d×%d)\n", c.name.c_str(), c.intrinsics.width,
                 c.intrinsics.height);
  }

  SessionWriterOptions wo;
  wo.notes = "recorded by breathcam record from";
  for (const std::string& e : a.subscribe) wo.notes += " " + e;
  if (no.server_clock) {
    wo.notes +=
        "; times: the server's clock, each agent's offset (agent − server) measured at "
        "the start:";
    std::string sep = " ";
    for (const net::NetworkCameraCount& c : net::network_counts(*source)) {
      wo.notes += sep + c.camera + " " + net::clock_text(c);
      sep = "; ";
    }
  } else {
    wo.notes += "; times: each agent's own clock";
  }
  SessionWriter writer(out.path(), names, intrinsics, wo);
  std::vector<int64_t> written(names.size(), 0);
  size_t warned = 0;
  auto print_warnings = [&] {  // losses, restarts: as they happen
    for (; warned < source->warnings().size(); ++warned)
      std::fprintf(stderr, "record: %s\n", source->warnings()[warned].c_str());
  };
  auto last_report = std::chrono::steady_clock::now();
  while (std::optional<Frame> f = source->next()) {
    writer.add_depth(f->camera, f->index, f->t_s, f->depth);
    if (f->ir) writer.add_ir(f->camera, f->index, f->t_s, *f->ir);
    ++written[f->camera];
    print_warnings();
    const auto now = std::chrono::steady_clock::now();
    if (now - last_report > std::chrono::seconds(5)) {
      last_report = now;
      int64_t n = 0;
      for (int64_t w : written) n += w;
      std::fprintf(stderr, "record: %lld frames written\n", static_cast<long long>(n));
    }
  }
  print_warnings();
  writer.finish();
  out.commit();
  std::printf("wrote %s%s:\n", a.out.c_str(), stop_requested() ? " (stopped by signal)" : "");
  for (const net::NetworkCameraCount& s : net::network_counts(*source)) {
    int64_t w = 0;
    for (size_t c = 0; c < names.size(); ++c)
      if (names[c] == s.camera) w = written[c];
    std::printf("  %s: %lld frames written, %llu received, %llu lost, %d agent run%s%s\n",
                s.camera.c_str(), static_cast<long long>(w),
                static_cast<unsigned long long>(s.received),
                static_cast<unsigned long long>(s.lost), s.runs, s.runs == 1 ? "" : "s",
                s.clock_estimates ? ("; clock " + net::clock_text(s)).c_str() : "");
  }
}

}  // namespace

void add_record_command(CLI::App& app) {
  auto a = std::make_shared<RecordArgs>();
  CLI::App* cmd = app.add_subcommand(
      "record", "Write the frames capture agents send (breathcam capture) as a session folder");
  cmd->add_option("--subscribe", a->subscribe,
                  "An agent's endpoint, e.g. tcp://127.0.0.1:5555 (repeatable, one per agent)")
      ->required();
  cmd->add_option("-o,--out", a->out, "Session folder to write")->required();
  cmd->add_option("--cameras", a->cameras,
                  "Cameras to wait for before writing (default: one per --subscribe)")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--duration", a->duration_s, "Stop after this many seconds (0: at Ctrl-C)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--wait", a->wait_s, "Wait this long for every camera's first frame, s")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--idle-stop", a->idle_stop_s,
                  "Stop when no frame has come for this long, s (0: never)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--force", a->force, "Replace the output folder if it exists");
  cmd->add_option("--clock", a->clock,
                  "server: every frame on this computer's clock (each agent's offset measured); "
                  "agent: the times the agents stamped")
      ->capture_default_str()
      ->check(CLI::IsMember({"server", "agent"}));
  cmd->callback([a] { run(*a); });
}

}  // namespace breathcam::app
