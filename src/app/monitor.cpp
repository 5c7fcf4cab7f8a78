// breathcam monitor: the live form of process. Frames flow through the same
// heightfield stage one at a time, each volume sample into the streaming
// breath monitor; breaths and alarms are printed and logged as they happen.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <thread>

#include "app/clinical_exports.h"
#include "app/commands.h"
#include "app/dashboard.h"
#include "app/fhir_periods.h"
#include "app/frame_input.h"
#include "app/mqtt_flags.h"
#include "app/network_flags.h"
#include "app/pipeline.h"
#include "app/serial_worker.h"
#include "app/sim_source.h"
#include "app/stop_signal.h"
#include "breath/breath_monitor.h"
#include "calib/calibrate.h"
#include "io/camera_file.h"
#include "io/error.h"
#include "io/session.h"
#include "net/network_source.h"
#include "report/edf_export.h"
#include "report/monitor_event_json.h"
#include "sim/presets.h"
#include "volume/auto_roi.h"
#include "ward/bed_publisher.h"

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

namespace breathcam::app {

namespace {

struct MonitorArgs {
  std::vector<std::string> inputs;     // a session, recordings, or sim:PRESET[/SESSION]
  std::vector<std::string> subscribe;  // or capture agents' endpoints
  std::string curve_keys;              // --subscribe: "" (loopback only) or the keys' folder
  std::string clock = "server";        // --subscribe: whose clock the frames are put on
  RecordingFlags recording;
  std::string rig, out, events;
  std::vector<double> roi;
  bool realtime = false;
  double duration_s = 90;  // sim: sources
  uint64_t seed = 1;       // sim: sources
  double fps = 30;         // sim: sources
  std::string http, http_token;
  double http_linger_s = 0;
  MqttFlags mqtt;  // --mqtt: the bed on the ward (docs/ward.md)
  std::string bed;
  FhirPeriodFlags fhir;  // --fhir-dir: a FHIR bundle every period
  BreathMonitorOptions monitor;
  PipelineOptions pipeline;
};

// One camera's link as the network source counts it (monitor --subscribe):
// frames received and lost, agent runs, and its clock's offset to this
// computer's (null on the agents' own clocks).
json network_json(const net::NetworkCameraCount& c) {
  json j = {{"camera", c.camera}, {"received", c.received}, {"lost", c.lost}, {"runs", c.runs}};
  j["clock"] = c.clock_estimates == 0 ? json(nullptr)
                                      : json{{"offset_s", c.clock_offset_s},
                                             {"uncertainty_s", c.clock_uncertainty_s},
                                             {"drift_ppm", c.clock_drift_ppm},
                                             {"estimates", c.clock_estimates}};
  return j;
}

std::string opt(const char* f, const std::optional<double>& v) {
  if (!v) return "  –  ";
  char buf[32];
  std::snprintf(buf, sizeof buf, f, *v);
  return buf;
}

void print_event(const MonitorEvent& e) {
  using K = MonitorEvent::Kind;
  const RollingFigures& f = e.figures;
  switch (e.kind) {
    case K::Breath:
      std::printf(
          "t %7.1f s  breath %3zu  Vt %6.1f mL  IT %.2f s   last minute: RR %s /min  Vt %s mL  "
          "IT %s s%s\n",
          e.t_s, static_cast<size_t>(f.breaths), e.breath.vt_ml, e.breath.it_s,
          opt("%5.1f", f.rr_bpm).c_str(), opt("%6.1f", f.vt_ml).c_str(),
          opt("%.2f", f.it_s).c_str(),
          f.thorax_share_pct || f.taa_deg
              ? ("  thorax " + opt("%.0f", f.thorax_share_pct) + " %  TAA " +
                 opt("%.0f", f.taa_deg) + "°" +
                 (f.phase_relation ? std::string(" ") + phase_relation_name(*f.phase_relation)
                                   : std::string()))
                    .c_str()
              : "");
      break;
    case K::AlarmRaised:
      std::printf("t %7.1f s  ALARM %s: %s\n", e.t_s, e.alarm.c_str(), e.message.c_str());
      break;
    case K::AlarmCleared:
      std::printf("t %7.1f s  alarm %s cleared: %s\n", e.t_s, e.alarm.c_str(), e.message.c_str());
      break;
    case K::Warning:
      std::printf("t %7.1f s  warning: %s\n", e.t_s, e.message.c_str());
      break;
  }
  std::fflush(stdout);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p / 100 * (v.size() - 1) + 0.5));
  return v[k];
}

// What the monitor reads: a session directory, or the simulator streaming live.
struct Opened {
  std::string label;
  SourceFactory make_source;
  Rig rig;
  std::optional<Roi> roi;
  std::string roi_from;
  std::shared_ptr<void> keep;         // owns what make_source refers to
  std::shared_ptr<FrameSource> live;  // --subscribe: the agents' stream, for its counts
};

// A live stream cannot start over: each opening continues where the last
// one stopped (the ROI search takes the stream's first seconds).
class Continued : public FrameSource {
 public:
  explicit Continued(std::shared_ptr<FrameSource> s) : s_(std::move(s)) {}
  const std::vector<CameraInfo>& cameras() const override { return s_->cameras(); }
  std::optional<Frame> next() override { return s_->next(); }
  const std::vector<std::string>& warnings() const override { return s_->warnings(); }

 private:
  std::shared_ptr<FrameSource> s_;
};

// What the monitor is doing, for the dashboard and the ward.
using StatusFn = std::function<void(const std::string&)>;

Opened open_source(const MonitorArgs& a, const StatusFn& status) {
  Opened o;
  if (!a.subscribe.empty()) {
    if (!a.inputs.empty()) throw Error("monitor: give a source or --subscribe, not both");
    if (a.rig.empty()) throw Error("monitor --subscribe: --rig RIG.json is required");
    o.rig = read_rig(a.rig);
    status("waiting for the capture agents");
    net::NetworkSourceOptions no;
    no.stop = stop_requested;
    no.server_clock = a.clock == "server";
    no.curve = net::subscriber_keys(a.curve_keys, a.subscribe);
    std::shared_ptr<FrameSource> live = net::open_network_source(a.subscribe, no);
    for (const std::string& e : a.subscribe) o.label += (o.label.empty() ? "" : " ") + e;
    o.make_source = [live] { return std::make_unique<Continued>(live); };
    o.keep = live;
    o.live = live;
    if (!a.roi.empty()) o.roi = parse_roi_flag(a.roi), o.roi_from = "--roi";
    return o;
  }
  if (a.inputs.empty())
    throw Error("monitor: give a source (a session, recordings, sim:…) or --subscribe");
  const std::string& source = a.inputs.front();
  if (is_sim_source(source)) {
    if (a.inputs.size() > 1) throw Error("monitor: a sim: source stands alone");
    sim::PresetOptions po;
    po.duration_s = a.duration_s;
    po.seed = a.seed;
    po.fps = a.fps;
    const SimSource sim = open_sim_source(source, po);
    const std::shared_ptr<sim::Preset> preset = sim.preset;
    const std::shared_ptr<sim::SimulatedSession> session = sim.session;
    o.label = source + " (" + sim.session_name + ")";
    o.make_source = [session] { return session->frame_source(); };
    if (!a.rig.empty()) {
      o.rig = read_rig(a.rig);
    } else {
      // No rig: calibrate from the preset's simulated board session, as `demo` does.
      status("calibrating from the simulated board");
      const sim::SimulatedSession calib(preset->sessions[0].spec);
      auto src = calib.frame_source();
      o.rig = calibrate(*src, preset->board, {}).rig;
      std::printf("calibrated from the simulated board session (no --rig given)\n");
    }
    struct Keep {
      std::shared_ptr<sim::Preset> p;
      std::shared_ptr<sim::SimulatedSession> s;
    };
    o.keep = std::make_shared<Keep>(Keep{preset, session});
  } else {
    auto input = std::make_shared<FrameInput>(open_frame_input(a.inputs, a.recording, "monitor"));
    if (a.rig.empty()) throw Error("monitor " + input->label + ": --rig RIG.json is required");
    o.rig = read_rig(a.rig);
    o.label = input->label;
    // `keep` holds the input.
    o.make_source = [in = input.get()] { return open_frames(*in); };
    if (input->session && input->session->roi)
      o.roi = *input->session->roi, o.roi_from = "session.json";
    o.keep = input;
  }
  if (!a.roi.empty()) {
    o.roi = parse_roi_flag(a.roi);
    o.roi_from = "--roi";
  }
  return o;
}

void run(const MonitorArgs& a) {
  catch_stop_signals();
  if (a.pipeline.method != "heightfield")
    throw Error("monitor: only --method heightfield runs live (poisson takes about 1 s a sample)");
  // The FHIR folder is checked before any long work.
  std::unique_ptr<FhirPeriods> fhir;
  if (!a.fhir.dir.empty())
    fhir = std::make_unique<FhirPeriods>(a.fhir, a.bed.empty() ? "breathcam" : a.bed);
  // The page comes up first, so a browser can wait through calibration and the ROI search.
  std::unique_ptr<Dashboard> dash;
  if (!a.http.empty()) {
    DashboardOptions d = parse_http_address(a.http);
    d.token = a.http_token;
    dash = std::make_unique<Dashboard>(d);
    std::printf("dashboard: %s\n", dash->url().c_str());
    std::fflush(stdout);
  }
  // The bed joins the ward before calibration, so the ward sees it starting.
  std::unique_ptr<ward::BedPublisher> bed;
  if (!a.mqtt.address.empty()) {
    ward::BedPublisherOptions bo;
    bo.bed = a.bed;
    bo.mqtt = mqtt_options(a.mqtt);
    bed = std::make_unique<ward::BedPublisher>(bo);
    std::printf("ward: bed %s publishing to %s under breathcam/v1/bed/%s/\n", a.bed.c_str(),
                a.mqtt.address.c_str(), a.bed.c_str());
    std::fflush(stdout);
  }
  const StatusFn status = [&](const std::string& text) {
    if (dash) dash->status(text);
    if (bed) bed->status(text);
  };
  Opened src = open_source(a, status);
  if (!src.roi) {
    status("finding the ROI");
    std::fprintf(stderr,
                 "monitor: no ROI given: looking for the breathing torso in the first %.0f s "
                 "of the stream (as fast as it can, before monitoring starts)…\n",
                 AutoRoiOptions{}.seconds);
    auto s = src.make_source();
    const AutoRoi found = find_breathing_roi(*s, src.rig);
    src.roi = found.roi;
    src.roi_from = "automatic";
  }
  std::printf("monitoring %s, ROI (%s) %s%s\n", src.label.c_str(), src.roi_from.c_str(),
              roi_flag(*src.roi).c_str(),
              a.realtime ? ", at recorded speed" : ", as fast as possible");
  std::fflush(stdout);

  fs::path events_path = a.events;
  if (events_path.empty())
    events_path = a.out.empty() ? fs::path("events.jsonl") : fs::path(a.out) / "events.jsonl";
  if (events_path.has_parent_path()) fs::create_directories(events_path.parent_path());
  std::ofstream events(events_path);
  if (!events) throw Error(events_path.string() + ": cannot write");
  auto log = [&](const json& j) { events << j.dump() << '\n' << std::flush; };

  auto source = src.make_source();
  HeightfieldStage stage(source->cameras(), src.rig, *src.roi, a.pipeline, a.out);
  BreathMonitorOptions mo = a.monitor;
  mo.breath = a.pipeline.breath;  // the final summary as process makes it
  BreathMonitor monitor(mo);
  std::vector<double> latency_ms;
  // From capture, where frames are on this computer's clock (capture agents,
  // --clock server: net/network_source.h puts each frame at the steady
  // clock's time it was captured): the sample's instant to when it is out.
  const bool capture_clock = src.live != nullptr && a.clock == "server";
  std::vector<double> capture_latency_ms;
  // …and after the first second of samples: the start (agents joining one by
  // one, their clocks measured, the frames queued meanwhile) left out.
  std::vector<double> capture_steady_ms;
  std::optional<double> first_sample_t;
  size_t warnings_seen = 0;
  const auto wall0 = Clock::now();
  std::optional<double> t0;
  // Each alarm, raised to cleared, for the EDF+ file of -o.
  std::vector<EdfAnnotation> alarms;
  std::map<std::string, double> raised_at;
  auto handle = [&](const std::vector<MonitorEvent>& evs) {
    for (const auto& e : evs) {
      if (e.kind == MonitorEvent::Kind::AlarmRaised) raised_at[e.alarm] = e.t_s;
      if (e.kind == MonitorEvent::Kind::AlarmCleared && raised_at.count(e.alarm)) {
        alarms.push_back({raised_at[e.alarm], e.t_s - raised_at[e.alarm], "Alarm " + e.alarm});
        raised_at.erase(e.alarm);
      }
      print_event(e);
      const json j = monitor_event_json(e);
      log(j);
      if (dash) dash->event(j.dump());
      if (bed) bed->event(e);
    }
  };
  status("monitoring " + src.label);
  // Each FHIR bundle as a line and an event; its period ended now when the
  // frames come as they are captured (from agents, or replayed at recorded speed).
  ReportContext fhir_context;
  fhir_context.session = src.label;
  fhir_context.method = a.pipeline.method;
  const bool live = src.live != nullptr || a.realtime;
  if (fhir)
    std::printf("FHIR: a bundle every %g s of stream into %s, from number %lld%s\n", a.fhir.every_s,
                fhir->dir().c_str(), fhir->next(),
                live ? "" : " (not live: the bundles carry no effective time)");
  auto fhir_written = [&](double t, const std::string& path) {
    if (path.empty()) return;
    std::printf("[%7.2f s] FHIR bundle %s\n", t, path.c_str());
    log(json{{"type", "fhir"}, {"t_s", t}, {"file", path}});
  };
  // The volume stage's warnings, and the source's (frames lost on the
  // network, an agent restarted, a recording cut short), as events.
  size_t source_warnings_seen = 0;
  auto warn = [&](double t, const std::string& message) {
    MonitorEvent e;
    e.kind = MonitorEvent::Kind::Warning;
    e.t_s = t;
    e.message = message;
    e.figures = monitor.figures();
    handle({e});
  };
  // (Taken from the stage and the source on the frames' thread; warned of on the worker's.)
  auto new_volume_warnings = [&] {
    std::vector<std::string> out;
    auto take = [&](const std::vector<std::string>& w, size_t& seen) {
      for (; seen < w.size(); ++seen) out.push_back(w[seen]);
    };
    take(stage.warnings(), warnings_seen);
    take(source->warnings(), source_warnings_seen);
    return out;
  };
  auto volume_warnings = [&](double t, const std::vector<std::string>& taken) {
    for (const std::string& w : taken) warn(t, w);
    // The broker connection lost and back, as warnings (the monitor goes on).
    if (bed)
      for (const std::string& w : bed->take_events()) warn(t, w);
  };
  // The agents' links as events: a camera's line when it is first seen, when
  // it loses frames or its agent restarts, and at each new clock estimate.
  std::map<std::string, net::NetworkCameraCount> network_logged;
  auto network_events = [&](double t, const std::vector<net::NetworkCameraCount>& counts) {
    for (const net::NetworkCameraCount& c : counts) {
      const auto it = network_logged.find(c.camera);
      if (it != network_logged.end() && it->second.lost == c.lost && it->second.runs == c.runs &&
          it->second.clock_estimates == c.clock_estimates &&
          it->second.clock_uncertainty_s == c.clock_uncertainty_s &&
          it->second.clock_offset_s == c.clock_offset_s)
        continue;
      network_logged[c.camera] = c;
      json j = {{"type", "network"}, {"t_s", t}};
      j.update(network_json(c));
      log(j);
      if (dash) dash->event(j.dump());
    }
  };
  int64_t frames = 0;
  std::vector<std::string> cameras_stopped;  // (the worker's)
  // The breath analysis and all that follows a sample (events, the ward,
  // FHIR) run in order on a thread of their own, so that a window's analysis
  // (about 10 ms every 0.25 s of stream) never holds up the next frames'
  // volume. What they need of the stage and the source is taken here.
  SerialWorker after_volume;
  // The regional curves, once the thorax–abdomen line is decided, with their
  // samples (the stage's k-th region value is its k-th sample's).
  size_t regions_given = 0;
  auto fresh_regions = [&] {
    std::vector<RegionVolumes> v = stage.take_regions();
    const std::vector<VolumeSample>& all = stage.samples();
    v.resize(std::min(v.size(), all.size() - regions_given));
    const auto from = all.begin() + static_cast<std::ptrdiff_t>(regions_given);
    regions_given += v.size();
    return std::pair{std::vector<VolumeSample>(from, from + static_cast<std::ptrdiff_t>(v.size())),
                     regional_curves(v)};
  };
  // Ctrl-C (or SIGTERM) ends the stream: everything so far is summarised and written.
  while (!stop_requested()) {
    std::optional<Frame> f = source->next();
    if (!f) break;
    if (!t0) t0 = f->t_s;
    if (a.realtime)
      std::this_thread::sleep_until(wall0 + std::chrono::duration_cast<Clock::duration>(
                                                std::chrono::duration<double>(f->t_s - *t0)));
    const auto arrived = Clock::now();
    std::vector<VolumeSample> samples = stage.push(*f);
    auto regions = fresh_regions();
    ++frames;
    const auto out = Clock::now();
    for (const auto& s : samples) {
      latency_ms.push_back(std::chrono::duration<double, std::milli>(out - arrived).count());
      if (capture_clock) {
        capture_latency_ms.push_back(
            1e3 * (std::chrono::duration<double>(out.time_since_epoch()).count() - s.t_s));
        if (!first_sample_t) first_sample_t = s.t_s;
        if (s.t_s > *first_sample_t + 1) capture_steady_ms.push_back(capture_latency_ms.back());
      }
      if (dash) dash->sample(s);
    }
    std::vector<std::string> warnings = new_volume_warnings();
    std::vector<net::NetworkCameraCount> counts;
    if (src.live) counts = net::network_counts(*src.live);
    std::vector<std::string> stopped = stage.cameras_stopped();
    std::vector<std::string> used;
    if (fhir && !samples.empty()) used = stage.cameras_used();
    after_volume.post([&, t = f->t_s, samples = std::move(samples), warnings = std::move(warnings),
                       counts = std::move(counts), stopped = std::move(stopped),
                       used = std::move(used), regions = std::move(regions)] {
      if (!regions.first.empty()) monitor.add_regions(regions.first, regions.second);
      for (const auto& s : samples) {
        if (bed) bed->sample(s);
        handle(monitor.push(s));
        if (fhir) {
          fhir_context.cameras_used = used;
          fhir_written(s.t_s, fhir->sample(s.t_s, monitor, fhir_context, live));
        }
      }
      if (samples.empty()) handle(monitor.tick(t));
      volume_warnings(t, warnings);
      network_events(t, counts);
      // A camera left out is an alarm while the others carry the monitoring.
      if (stopped != cameras_stopped) {
        std::string names;
        for (const auto& n : stopped) names += (names.empty() ? "" : ", ") + n;
        handle(monitor.set_alarm("camera_lost", !stopped.empty(), t,
                                 stopped.empty() ? "every camera is sending again"
                                                 : names + " stopped sending frames; monitoring "
                                                           "goes on with the others"));
        cameras_stopped = stopped;
      }
    });
  }
  after_volume.drain();
  {
    const std::vector<VolumeSample> last = stage.finish();
    const auto regions = fresh_regions();
    if (!regions.first.empty()) monitor.add_regions(regions.first, regions.second);
    for (const auto& s : last) handle(monitor.push(s));
  }
  handle(monitor.finish());
  if (fhir && !monitor.curve().empty()) {
    fhir_context.cameras_used = stage.cameras_used();
    fhir_written(monitor.curve().back().t_s, fhir->finish(monitor, fhir_context, live));
  }
  if (bed) {
    bed->finish();
    const net::MqttCounts c = bed->counts();
    std::printf(
        "ward: bed %s: %llu messages published, %llu of %llu QoS 1 acknowledged, %llu "
        "dropped, %llu connection%s\n",
        a.bed.c_str(), static_cast<unsigned long long>(c.published),
        static_cast<unsigned long long>(c.acknowledged),
        static_cast<unsigned long long>(c.acknowledged + c.pending),
        static_cast<unsigned long long>(c.dropped), static_cast<unsigned long long>(c.connections),
        c.connections == 1 ? "" : "s");
  }
  const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();

  if (stage.samples().empty())
    throw Error(src.label + ": no volume sample: the ROI " + roi_flag(*src.roi) +
                " is empty or unseen");
  PipelineResult res;
  res.roi = *src.roi;
  res.roi_from = src.roi_from;
  res.curve = stage.samples();
  res.warnings = stage.warnings();
  res.cameras_used = stage.cameras_used();
  res.coverage = stage.mean_coverage();
  res.seconds = wall;
  res.breaths = monitor.summary();
  res.regions = stage.regions();
  add_breath_details(res);
  const double span = res.curve.back().t_s - res.curve.front().t_s;
  std::printf("\nend of stream: %lld frames, %.1f s of recording in %.1f s (%.1f× real time)\n",
              static_cast<long long>(frames), span, wall, wall > 0 ? span / wall : 0.0);
  if (src.live)
    for (const net::NetworkCameraCount& c : net::network_counts(*src.live))
      std::printf("  %s: %llu frames received, %llu lost on the way, %d agent run%s%s\n",
                  c.camera.c_str(), static_cast<unsigned long long>(c.received),
                  static_cast<unsigned long long>(c.lost), c.runs, c.runs == 1 ? "" : "s",
                  c.clock_estimates ? ("; clock offset " + net::clock_text(c)).c_str() : "");
  // A latency's line and its summary percentiles.
  auto print_latency = [](const char* what, const std::vector<double>& ms, const char* goal) {
    std::printf(
        "latency, %s → volume sample out, over %zu samples: median %.2f ms, p95 %.2f ms, "
        "p99 %.2f ms, max %.2f ms%s\n",
        what, ms.size(), percentile(ms, 50), percentile(ms, 95), percentile(ms, 99),
        percentile(ms, 100), goal);
  };
  auto latency_json = [](const std::vector<double>& ms) {
    return json{{"p50", percentile(ms, 50)},
                {"p95", percentile(ms, 95)},
                {"p99", percentile(ms, 99)},
                {"max", percentile(ms, 100)}};
  };
  print_latency("frame in", latency_ms, " (goal ≤ 50 ms)");
  if (capture_clock) {
    print_latency("capture", capture_latency_ms, "");
    if (!capture_steady_ms.empty())
      print_latency("capture (after the first second)", capture_steady_ms, "");
  }
  std::printf("whole recording (as process reports it):\n");
  print_pipeline_summary(a.pipeline, res);
  json summary = {{"type", "summary"},
                  {"t_s", res.curve.back().t_s},
                  {"breaths", res.breaths.breaths.size()},
                  {"rr_bpm", optional_json(res.breaths.rr_bpm)},
                  {"vt_ml", optional_json(res.breaths.vt_ml)},
                  {"it_s", optional_json(res.breaths.it_s)},
                  {"te_s", optional_json(res.breaths.te_s)},
                  {"ie_ratio", optional_json(res.breaths.ie_ratio)},
                  {"minute_volume_l_min", optional_json(res.breaths.minute_volume_l_min)},
                  {"rr_source", res.breaths.rr_source},
                  {"quality", res.breaths.quality},
                  {"latency_ms", latency_json(latency_ms)}};
  if (capture_clock) summary["capture_latency_ms"] = latency_json(capture_latency_ms);
  if (src.live) {
    summary["network"] = json::array();
    for (const net::NetworkCameraCount& c : net::network_counts(*src.live))
      summary["network"].push_back(network_json(c));
  }
  if (bed) {
    const net::MqttCounts c = bed->counts();
    summary["mqtt"] = {
        {"bed", a.bed},         {"published", c.published}, {"acknowledged", c.acknowledged},
        {"pending", c.pending}, {"dropped", c.dropped},     {"connections", c.connections}};
  }
  log(summary);
  if (dash) {
    dash->event(summary.dump());
    dash->status("ended: " + src.label);
  }
  std::printf("events: %s\n", events_path.string().c_str());
  if (!a.out.empty()) {
    const ReportContext rc = write_pipeline_outputs(a.out, src.label, a.pipeline, res);
    // The curve and its breaths as EDF+, with every alarm as an annotation
    // (one still raised at the end: an instant). Onsets kept on the curve.
    for (const auto& [name, t] : raised_at) alarms.push_back({t, std::nullopt, "Alarm " + name});
    const double t0 = res.curve.front().t_s, t1 = res.curve.back().t_s;
    for (EdfAnnotation& x : alarms) x.t_s = std::clamp(x.t_s, t0, t1);
    std::sort(alarms.begin(), alarms.end(),
              [](const EdfAnnotation& x, const EdfAnnotation& y) { return x.t_s < y.t_s; });
    EdfOptions eo;
    eo.recording = edf_recording_name(src.label);
    std::string edf = ", volume.edf";
    try {  // the other outputs stand without it (a curve of one sample, say)
      // With regions, their curves as extra signals, as `process --edf` writes them.
      const RegionalCurves regions = rc.regions ? regional_curves(res.regions) : RegionalCurves{};
      write_edf_plus((fs::path(a.out) / "volume.edf").string(), res.curve, res.breaths, alarms, eo,
                     rc.regions ? &regions : nullptr);
    } catch (const Error& e) {
      std::fprintf(stderr, "monitor: warning: no EDF+ file: %s\n", e.what());
      edf.clear();
    }
    std::printf("wrote %s: volume.csv, report.json, volume.svg, roi.json%s\n", a.out.c_str(),
                edf.c_str());
  }
  if (dash && a.http_linger_s > 0) {
    std::printf("dashboard stays up for %.0f s: %s\n", a.http_linger_s, dash->url().c_str());
    std::fflush(stdout);
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(a.http_linger_s));
    while (!stop_requested() && Clock::now() < until)  // Ctrl-C ends it early
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

}  // namespace

void add_monitor_command(CLI::App& app) {
  auto a = std::make_shared<MonitorArgs>();
  CLI::App* cmd = app.add_subcommand(
      "monitor", "Live monitoring: breaths, rolling RR / Vt / IT and alarms as frames arrive");
  cmd->add_option("source", a->inputs,
                  "A session folder, recordings (.mkv, .bag; one per camera) or a folder of "
                  "them, or sim:PRESET[/SESSION] (the simulator streaming live), e.g. sim:apnea");
  cmd->add_option("--subscribe", a->subscribe,
                  "Capture agents' endpoints instead of a source (breathcam capture --publish; "
                  "repeatable, one per agent)");
  cmd->add_option("--clock", a->clock,
                  "--subscribe: server (each agent's clock offset measured, frames on this "
                  "computer's clock) or agent (the agents' own stamps)")
      ->capture_default_str()
      ->check(CLI::IsMember({"server", "agent"}));
  add_curve_keys_flag(cmd, a->curve_keys, false);
  add_recording_flags(cmd, a->recording);
  cmd->add_option("--rig", a->rig, "Rig file (sim: sources without it calibrate in memory)");
  cmd->add_flag("--realtime", a->realtime,
                "Replay at recorded speed (default: as fast as possible)");
  cmd->add_option("-o,--out", a->out,
                  "Also write process's outputs here at the end (report.json, volume.csv, …)");
  cmd->add_option("--events", a->events, "Event log (default: OUT/events.jsonl or ./events.jsonl)");
  cmd->add_option("--roi", a->roi,
                  "ROI xmin,ymin,zmin,xmax,ymax,zmax, m (default: session.json, else found)")
      ->delimiter(',')
      ->expected(6);
  cmd->add_option("--apnea-s", a->monitor.apnea_s, "No breath for longer than this: apnea alarm, s")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--window-s", a->monitor.window_s, "Rolling figures over this much, s")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--signal-lost-s", a->monitor.signal_lost_s,
                  "No volume sample for this long: signal-lost alarm, s")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--duration", a->duration_s, "sim: sources: length of the stream, s")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", a->seed, "sim: sources: random seed")->capture_default_str();
  cmd->add_option("--fps", a->fps, "sim: sources: frame rate, Hz")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--http", a->http,
                  "Serve the live dashboard at HOST:PORT (e.g. 127.0.0.1:8080; port 0: any)");
  cmd->add_option("--http-token", a->http_token,
                  "Required to listen beyond loopback; open the page with ?token=…");
  cmd->add_option("--http-linger", a->http_linger_s,
                  "Keep the dashboard up this long after the stream ends, s")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  CLI::Option* mqtt = add_mqtt_flags(
      cmd, a->mqtt, "Publish this bed to the ward: the MQTT broker at HOST:PORT (docs/ward.md)");
  CLI::Option* bed = cmd->add_option(
      "--bed", a->bed, "--mqtt: this bed's ID in the topics (letters, digits, . _ -)");
  mqtt->needs(bed);
  bed->needs(mqtt);
  add_fhir_period_flags(cmd, a->fhir);
  add_pipeline_flags(cmd, a->pipeline);
  a->pipeline.progress = false;
  cmd->callback([a] { run(*a); });
}

}  // namespace breathcam::app
