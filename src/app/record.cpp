// breathcam record: the frames that capture agents send (docs/network.md),
// written as a spec §3 session as they arrive, valid on disk after every
// frame (io/session_appender.h), and continued with --resume.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "app/network_flags.h"
#include "app/stop_signal.h"
#include "io/error.h"
#include "io/session_appender.h"
#include "net/network_source.h"

namespace fs = std::filesystem;

namespace breathcam::app {

namespace {

struct RecordArgs {
  std::vector<std::string> subscribe;
  std::string curve_keys;  // "": loopback only
  std::string out;
  int cameras = 0;  // 0: one per --subscribe
  double duration_s = 0;
  double wait_s = 30;
  double idle_stop_s = 0;
  bool force = false, resume = false;
  std::string clock = "server";
};

void run(const RecordArgs& a) {
  catch_stop_signals();
  if (a.resume && !fs::exists(fs::path(a.out) / "session.json"))
    fail(a.out, "cannot resume: not a session (no session.json)");
  if (!a.resume && !a.force && fs::exists(a.out) &&
      !(fs::is_directory(a.out) && fs::is_empty(a.out)))
    fail(a.out,
         "exists and is not an empty folder (continue it with --resume, or replace it with "
         "--force)");
  net::NetworkSourceOptions no;
  no.cameras = a.cameras;
  no.wait_s = a.wait_s;
  no.idle_end_s = a.idle_stop_s;
  no.duration_s = a.duration_s;
  no.stop = stop_requested;
  no.server_clock = a.clock == "server";
  no.curve = net::subscriber_keys(a.curve_keys, a.subscribe);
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

  SessionAppenderOptions wo;
  wo.notes = std::string(a.resume ? "resumed" : "recorded") + " by breathcam record from";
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
  // The folder is made only now that the cameras are known: a record that
  // never heard from its agents leaves nothing behind.
  if (a.force && !a.resume) {
    std::error_code ec;
    fs::remove_all(a.out, ec);
    if (ec) fail(a.out, "cannot replace: " + ec.message());
  }
  const std::unique_ptr<SessionAppender> writer =
      a.resume ? SessionAppender::resume(a.out, names, intrinsics, wo)
               : SessionAppender::create(a.out, names, intrinsics, wo);
  std::vector<int64_t> before(names.size()), written(names.size(), 0), skipped(names.size(), 0);
  // Resumed: each camera's time from the earlier run's last frame to this
  // run's first (the frames sent then had no server), and this run's span.
  std::vector<double> between(names.size(), 0), first_t(names.size(), 0), last_t(names.size(), 0);
  for (size_t c = 0; c < names.size(); ++c) {
    before[c] = writer->depth_frames(static_cast<int>(c));
    if (before[c] > 0) {
      last_t[c] = *writer->last_depth_time(static_cast<int>(c));
      std::fprintf(stderr, "record: %s holds %lld frames up to t = %.3f s; continuing\n",
                   names[c].c_str(), static_cast<long long>(before[c]), last_t[c]);
    }
  }
  size_t warned = 0;
  auto print_warnings = [&] {  // losses, restarts: as they happen
    for (; warned < source->warnings().size(); ++warned)
      std::fprintf(stderr, "record: %s\n", source->warnings()[warned].c_str());
  };
  auto total = [](const std::vector<int64_t>& v) {
    int64_t n = 0;
    for (int64_t x : v) n += x;
    return n;
  };
  auto last_report = std::chrono::steady_clock::now();
  try {
    while (std::optional<Frame> f = source->next()) {
      // A frame at a time the session already holds (a resumed session whose
      // agents' clocks went back) cannot go into its index: counted, skipped.
      if (!writer->add_depth(f->camera, f->t_s, f->depth)) {
        if (skipped[f->camera]++ == 0)
          std::fprintf(stderr,
                       "record: %s: a frame at t = %.3f s, not after the session's last (%.3f s): "
                       "skipped (and any more such)\n",
                       names[f->camera].c_str(), f->t_s, *writer->last_depth_time(f->camera));
        continue;
      }
      if (f->ir) writer->add_ir(f->camera, f->t_s, *f->ir);
      const int c = f->camera;
      if (written[c] == 0) {
        first_t[c] = f->t_s;
        if (before[c] > 0) {
          // The session's last frame before this one was the earlier run's.
          between[c] = f->t_s - last_t[c];
          std::fprintf(stderr,
                       "record: %s: %.2f s from the earlier run's last frame to this run's "
                       "first: what the agent sent then reached no server\n",
                       names[c].c_str(), between[c]);
        }
      }
      last_t[c] = f->t_s;
      ++written[c];
      print_warnings();
      const auto now = std::chrono::steady_clock::now();
      if (now - last_report > std::chrono::seconds(5)) {
        last_report = now;
        std::fprintf(stderr, "record: %lld frames written\n",
                     static_cast<long long>(total(written)));
      }
    }
  } catch (const Error& e) {
    // Disk full, say: the session holds every frame before the one that failed.
    throw Error(std::string(e.what()) + "; " + a.out + " is a valid session of " +
                std::to_string(total(before) + total(written)) +
                " frames written before it (continue it with --resume)");
  }
  print_warnings();
  std::printf("wrote %s%s:\n", a.out.c_str(), stop_requested() ? " (stopped by signal)" : "");
  for (const net::NetworkCameraCount& s : net::network_counts(*source)) {
    int64_t w = 0, earlier = 0, skip = 0;
    std::string gap;
    for (size_t c = 0; c < names.size(); ++c) {
      if (names[c] != s.camera) continue;
      w = written[c], earlier = before[c], skip = skipped[c];
      // The frames the gap between the runs held, at this run's own rate.
      if (earlier > 0 && written[c] >= 2) {
        const double interval = (last_t[c] - first_t[c]) / (written[c] - 1);
        char buf[160];
        std::snprintf(
            buf, sizeof buf, "; %.2f s between the runs, about %lld frames that reached no server",
            between[c],
            std::max(0LL, static_cast<long long>(std::llround(between[c] / interval)) - 1));
        gap = buf;
      }
    }
    std::printf(
        "  %s: %lld frames written%s%s, %llu received, %llu lost, %d agent run%s%s%s\n",
        s.camera.c_str(), static_cast<long long>(w),
        earlier ? (" (after " + std::to_string(earlier) + " of an earlier run)").c_str() : "",
        skip ? (", " + std::to_string(skip) + " skipped (not after the last)").c_str() : "",
        static_cast<unsigned long long>(s.received), static_cast<unsigned long long>(s.lost),
        s.runs, s.runs == 1 ? "" : "s", gap.c_str(),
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
  add_curve_keys_flag(cmd, a->curve_keys, false);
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
  cmd->add_flag("--resume", a->resume,
                "Continue the session in the output folder (one that record wrote, killed or "
                "stopped): the same cameras, frames appended after its last")
      ->excludes("--force");
  cmd->add_option("--clock", a->clock,
                  "server: every frame on this computer's clock (each agent's offset measured); "
                  "agent: the times the agents stamped")
      ->capture_default_str()
      ->check(CLI::IsMember({"server", "agent"}));
  cmd->callback([a] { run(*a); });
}

}  // namespace breathcam::app
