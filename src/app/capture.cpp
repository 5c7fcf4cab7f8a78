// breathcam capture: one camera's frames, as they are captured, sent to a
// server over the network (docs/network.md), as each camera computer of the
// paper's rig does. The source is replayed (or rendered) at its own rate.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <random>
#include <thread>

#include "app/commands.h"
#include "app/frame_input.h"
#include "app/network_flags.h"
#include "app/sim_source.h"
#include "app/stop_signal.h"
#include "io/error.h"
#include "net/clock_sync.h"
#include "net/frame_link.h"

namespace breathcam::app {

namespace {

struct CaptureArgs {
  std::vector<std::string> inputs;
  RecordingFlags recording;
  std::string publish = "tcp://127.0.0.1:5555";
  std::string curve_keys;   // "": no encryption (loopback only)
  std::string camera_name;  // "": the source's name for the camera
  double duration_s = 0;
  double wait_subscriber_s = 30;
  int subscribers = 1;  // servers to wait for
  int queue_frames = 60;
  // sim: sources
  double sim_duration_s = 60;
  uint64_t seed = 1;
  double fps = 30;
  // To test the server's clock estimate: the agent's clock shifted and drifting.
  double clock_shift_s = 0, clock_drift_ppm = 0;
};

// One camera's frames from the start, and its name and intrinsics.
struct OneCamera {
  std::unique_ptr<FrameSource> source;
  int camera = 0;  // its index among the source's cameras
  CameraInfo info;
  std::shared_ptr<void> keep;  // what the source refers to
};

int pick_camera(const std::vector<CameraInfo>& cameras, const std::string& want,
                const std::string& what) {
  std::string names;
  for (size_t k = 0; k < cameras.size(); ++k) {
    if (cameras[k].name == want) return static_cast<int>(k);
    names += (names.empty() ? "" : ", ") + cameras[k].name;
  }
  if (want.empty() && cameras.size() == 1) return 0;
  throw Error(what + (want.empty()
                          ? " has several cameras (" + names + "): choose one with #CAMERA after it"
                          : ": no camera \"" + want + "\" (its cameras: " + names + ")"));
}

OneCamera open_camera(const CaptureArgs& a) {
  std::string first = a.inputs.front(), camera;
  if (const size_t hash = first.rfind('#'); hash != std::string::npos)
    camera = first.substr(hash + 1), first = first.substr(0, hash);
  OneCamera o;
  if (is_sim_source(first)) {
    if (a.inputs.size() > 1) throw Error("capture: a sim: source stands alone");
    sim::PresetOptions po;
    po.duration_s = a.sim_duration_s;
    po.seed = a.seed;
    po.fps = a.fps;
    auto sim = std::make_shared<SimSource>(open_sim_source(first, po));
    o.source = sim->session->frame_source();
    o.keep = sim;
  } else {
    std::vector<std::string> inputs = a.inputs;
    inputs.front() = first;
    auto in = std::make_shared<FrameInput>(
        open_frame_input(inputs, a.recording, "capture", {true, false}));
    o.source = open_frames(*in);
    o.keep = in;
  }
  o.camera = pick_camera(o.source->cameras(), camera, first);
  o.info = o.source->cameras()[o.camera];
  if (!a.camera_name.empty()) o.info.name = a.camera_name;
  return o;
}

std::string new_run_id() {
  std::random_device rd;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%08x%08x", rd(), rd());
  return buf;
}

void run(const CaptureArgs& a) {
  catch_stop_signals();
  // Frames leave this computer encrypted or not at all (docs/network.md, "Security").
  const std::optional<net::CurveKeys> keys = net::publisher_keys(a.curve_keys, a.publish);
  OneCamera cam = open_camera(a);
  net::PublisherOptions po;
  po.queue_frames = a.queue_frames;
  po.curve = keys;
  // Servers let in or refused, from the ZAP handlers' threads.
  const auto log = [](const std::string& s) { std::fprintf(stderr, "capture: %s\n", s.c_str()); };
  po.log = log;
  // The frames at --publish, the agent's clock at its port + 1 (for a port
  // of the system's choosing, one whose next port is free too).
  // (Declared before the responder, whose thread reads them until it ends.)
  std::atomic<bool> replaying{false};
  std::chrono::steady_clock::time_point wall0;
  double t0 = 0;  // the first frame's time; with wall0, set before `replaying`
  const auto agent_clock = [&](double t) {
    return a.clock_shift_s + t * (1 + a.clock_drift_ppm * 1e-6);
  };
  std::unique_ptr<net::FramePublisher> publisher;
  std::unique_ptr<net::ClockResponder> clock;
  const bool any_port = a.publish.size() > 2 && (a.publish.substr(a.publish.size() - 2) == ":*" ||
                                                 a.publish.substr(a.publish.size() - 2) == ":0");
  for (int attempt = 0; !clock; ++attempt) {
    publisher = std::make_unique<net::FramePublisher>(a.publish, po);
    try {
      clock = std::make_unique<net::ClockResponder>(
          net::clock_endpoint(publisher->endpoint()), cam.info.name,
          [&]() -> std::optional<double> {
            if (!replaying) return std::nullopt;
            return agent_clock(
                t0 +
                std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
          },
          keys, log);
    } catch (const Error&) {
      if (!any_port || attempt >= 20) throw;
    }
  }
  net::FramePublisher& pub = *publisher;
  if (keys)
    std::fprintf(stderr, "capture: encrypted (CURVE, %s's pair); %zu server%s authorised (%s)\n",
                 keys->name.c_str(), keys->authorized.size(),
                 keys->authorized.size() == 1 ? "" : "s", (keys->dir + "/authorized").c_str());
  std::printf("capture: %s (%d×%d) on %s\n", cam.info.name.c_str(), cam.info.intrinsics.width,
              cam.info.intrinsics.height, pub.endpoint().c_str());
  std::fflush(stdout);
  if (a.wait_subscriber_s > 0 && !pub.wait_for_subscriber(a.wait_subscriber_s, a.subscribers) &&
      !stop_requested())
    std::fprintf(stderr,
                 "capture: warning: %d of %d subscriber%s after %.0f s; sending anyway (frames "
                 "nobody receives are gone)\n",
                 pub.subscribers(), a.subscribers, a.subscribers == 1 ? "" : "s",
                 a.wait_subscriber_s);
  const std::string run_id = new_run_id();
  wall0 = std::chrono::steady_clock::now();
  uint64_t seq = 0;
  auto last_report = wall0;
  while (!stop_requested()) {
    std::optional<Frame> f = cam.source->next();
    if (!f) break;
    if (f->camera != cam.camera) continue;
    if (seq == 0) {
      t0 = f->t_s;
      replaying = true;  // the clock answers from here on
    }
    // At the recorded pace: frame t is sent t − t0 after the first.
    const auto due = wall0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                 std::chrono::duration<double>(f->t_s - t0));
    while (!stop_requested() && std::chrono::steady_clock::now() < due)
      std::this_thread::sleep_until(
          std::min(due, std::chrono::steady_clock::now() + std::chrono::milliseconds(100)));
    if (a.duration_s > 0 && f->t_s - t0 > a.duration_s) break;
    net::WireFrame w;
    w.camera = cam.info.name;
    w.run = run_id;
    w.seq = seq++;
    w.t_s = agent_clock(f->t_s);
    w.intrinsics = cam.info.intrinsics;
    w.depth = std::move(f->depth);
    w.ir = std::move(f->ir);
    pub.send(w);
    const auto now = std::chrono::steady_clock::now();
    if (now - last_report > std::chrono::seconds(5)) {
      last_report = now;
      std::fprintf(stderr, "capture: %llu frames sent, %llu dropped, %d subscriber%s\n",
                   static_cast<unsigned long long>(pub.sent()),
                   static_cast<unsigned long long>(pub.dropped()), pub.subscribers(),
                   pub.subscribers() == 1 ? "" : "s");
    }
  }
  // Let the last frames leave before the socket closes.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::printf("capture: %s: %llu frames sent, %llu dropped (a subscriber's queue full)%s%s\n",
              cam.info.name.c_str(), static_cast<unsigned long long>(pub.sent()),
              static_cast<unsigned long long>(pub.dropped()),
              keys ? ("; " + std::to_string(pub.refused()) + " connection" +
                      (pub.refused() == 1 ? "" : "s") + " refused")
                         .c_str()
                   : "",
              stop_requested() ? "; stopped by signal" : "");
}

}  // namespace

void add_capture_command(CLI::App& app) {
  auto a = std::make_shared<CaptureArgs>();
  CLI::App* cmd = app.add_subcommand(
      "capture", "Send one camera's frames to a server as they are captured (a camera computer)");
  cmd->add_option("source", a->inputs,
                  "A session folder or recording, with #CAMERA to choose a camera; or "
                  "sim:PRESET[/SESSION]#CAMERA (the simulator rendering live)")
      ->required();
  cmd->add_option("--publish", a->publish,
                  "ZeroMQ endpoint to bind, e.g. tcp://127.0.0.1:5555 (port *: any; an address "
                  "but loopback needs --curve-keys)")
      ->capture_default_str();
  cmd->add_option("--camera-name", a->camera_name,
                  "Send the camera under this name (default: the source's), e.g. to tell apart "
                  "two sources' cam0");
  cmd->add_option("--duration", a->duration_s, "Stop after this many seconds of frames (0: all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--wait-subscriber", a->wait_subscriber_s,
                  "Wait this long for a server before sending, s (0: start at once)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--subscribers", a->subscribers,
                  "How many servers --wait-subscriber waits for (a record and a monitor: 2)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_option("--queue-frames", a->queue_frames,
                  "Frames queued for a slow server before frames are dropped")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--sim-duration", a->sim_duration_s, "sim: sources: length, s")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "sim: sources: random seed")->capture_default_str();
  cmd->add_option("--fps", a->fps, "sim: sources: frame rate, Hz")->capture_default_str();
  cmd->add_option("--clock-shift", a->clock_shift_s,
                  "Testing: stamp frames (and answer clock requests) this many seconds off")
      ->capture_default_str();
  cmd->add_option("--clock-drift-ppm", a->clock_drift_ppm,
                  "Testing: the agent's clock runs this many parts per million fast")
      ->capture_default_str();
  add_curve_keys_flag(cmd, a->curve_keys, true);
  add_recording_flags(cmd, a->recording);
  cmd->callback([a] { run(*a); });
}

}  // namespace breathcam::app
