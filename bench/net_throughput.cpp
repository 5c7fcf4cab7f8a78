// The capture agents' transport on loopback (net/frame_link.h, docs/network.md):
// 512×424 depth frames (a Kinect v2's) from agents to one server, with and
// without CURVE encryption. Prints a Markdown table:
//  - paced: K agents at F fps each for S seconds into one subscriber: frames
//    received and lost, and the latency from just before send() to just after
//    receive() returned the decoded frame (p50, p95, p99, max);
//  - flat out: one agent sending as fast as the link takes frames (a full
//    queue: wait 0.1 ms and send the frame again), N frames: frames/s.
// Publisher and subscriber are threads of this one process, so both read
// the same steady clock; the latency is the transport's (encode, ZeroMQ,
// TCP on loopback, decode), not the capture-to-volume latency.
//
//   ./build/bench/net_throughput [--streams K] [--fps F] [--seconds S] [--frames N]
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "io/error.h"
#include "net/curve_keys.h"
#include "net/frame_link.h"

using namespace breathcam;
using namespace breathcam::net;
namespace fs = std::filesystem;

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

WireFrame kinect_frame(const std::string& camera, uint64_t seq) {
  WireFrame f;
  f.camera = camera;
  f.run = "bench";
  f.seq = seq;
  f.intrinsics.width = f.depth.width = 512;
  f.intrinsics.height = f.depth.height = 424;
  f.intrinsics.fx = f.intrinsics.fy = 365.5;
  f.intrinsics.cx = 256;
  f.intrinsics.cy = 212;
  f.depth.mm.resize(512 * 424);
  // Not constant (nothing here compresses, but keep it like a scene anyway).
  for (size_t i = 0; i < f.depth.mm.size(); ++i)
    f.depth.mm[i] = static_cast<uint16_t>(800 + (i * 7 + seq) % 2000);
  return f;
}

// The keys of an agent and a server that know each other, in a scratch folder.
struct Keys {
  std::string root;
  CurveKeys agent, server;
};

Keys make_keys() {
  Keys k;
  k.root = (fs::temp_directory_path() / ("net_throughput." + std::to_string(::getpid()))).string();
  const CurveKeyPair a = make_curve_key_pair(), s = make_curve_key_pair();
  write_curve_key_pair(k.root + "/agent", "agent", a, true);
  write_curve_key_pair(k.root + "/server", "server", s, true);
  fs::create_directories(k.root + "/agent/authorized");
  std::FILE* f = std::fopen((k.root + "/agent/authorized/server.key").c_str(), "w");
  std::fprintf(f, "%s\n", s.public_key.c_str());
  std::fclose(f);
  k.agent = read_curve_keys(k.root + "/agent");
  k.server = read_curve_keys(k.root + "/server");
  return k;
}

std::unique_ptr<FramePublisher> agent(const Keys* keys, int queue_frames) {
  PublisherOptions o;
  o.queue_frames = queue_frames;
  if (keys) o.curve = keys->agent;
  return std::make_unique<FramePublisher>("tcp://127.0.0.1:*", o);
}

std::unique_ptr<FrameSubscriber> server(const std::vector<std::string>& endpoints,
                                        const Keys* keys) {
  if (!keys) return std::make_unique<FrameSubscriber>(endpoints);
  CurveKeys k = keys->server;
  for (const std::string& e : endpoints) k.agents[e] = keys->agent.own.public_key;
  return std::make_unique<FrameSubscriber>(endpoints, k);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

struct Paced {
  uint64_t sent = 0, dropped = 0, received = 0, lost = 0;
  std::vector<double> latency_ms;
};

// K agents at F fps each into one server for S seconds.
Paced paced(const Keys* keys, int streams, double fps, double seconds) {
  std::vector<std::unique_ptr<FramePublisher>> pubs;
  std::vector<std::string> endpoints;
  for (int k = 0; k < streams; ++k) {
    pubs.push_back(agent(keys, 60));
    endpoints.push_back(pubs.back()->endpoint());
  }
  auto sub = server(endpoints, keys);
  for (auto& p : pubs)
    if (!p->wait_for_subscriber(10)) throw Error("no subscriber");
  const auto frames = static_cast<uint64_t>(fps * seconds);
  std::vector<std::thread> threads;
  const auto start = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
  for (int k = 0; k < streams; ++k)
    threads.emplace_back([&, k] {
      WireFrame f = kinect_frame("cam" + std::to_string(k), 0);
      for (uint64_t s = 0; s < frames; ++s) {
        std::this_thread::sleep_until(
            start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                        std::chrono::duration<double>((s + k / double(streams)) / fps)));
        f.seq = s;
        f.t_s = now_s();
        pubs[k]->send(f);
      }
    });
  Paced r;
  while (std::optional<WireFrame> f = sub->receive(1.0))
    r.latency_ms.push_back(1e3 * (now_s() - f->t_s));
  for (auto& t : threads) t.join();
  for (const auto& p : pubs) r.sent += p->sent(), r.dropped += p->dropped();
  for (const LinkCameraStats& s : sub->stats()) r.received += s.received, r.lost += s.lost;
  return r;
}

// One agent flat out: frames/s of `frames` frames, every one delivered.
double flat_out(const Keys* keys, uint64_t frames) {
  auto pub = agent(keys, 60);
  auto sub = server({pub->endpoint()}, keys);
  if (!pub->wait_for_subscriber(10)) throw Error("no subscriber");
  std::thread sender([&] {
    WireFrame f = kinect_frame("cam0", 0);
    for (uint64_t s = 0; s < frames; ++s) {
      f.seq = s;
      f.t_s = now_s();
      while (!pub->send(f)) std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  });
  uint64_t got = 0;
  double t0 = 0, t1 = 0;
  while (got < frames) {
    if (!sub->receive(5)) break;
    t1 = now_s();
    if (got++ == 0) t0 = t1;
  }
  sender.join();
  if (got < frames || sub->stats()[0].lost) throw Error("flat out: frames lost");
  return (got - 1) / (t1 - t0);
}

}  // namespace

int main(int argc, char** argv) {
  int streams = 4;
  double fps = 30, seconds = 10;
  uint64_t frames = 600;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--streams")) streams = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--fps")) fps = std::atof(argv[i + 1]);
    if (!std::strcmp(argv[i], "--seconds")) seconds = std::atof(argv[i + 1]);
    if (!std::strcmp(argv[i], "--frames")) frames = std::strtoull(argv[i + 1], nullptr, 10);
  }
  try {
    const Keys keys = make_keys();
    std::printf("512×424 depth frames (%zu bytes of depth each) on loopback\n\n",
                static_cast<size_t>(512 * 424 * 2));
    std::printf(
        "| link | paced: %d × %g fps, %g s: received / sent, lost, dropped | latency p50 / p95 / "
        "p99 / max, ms | flat out, 1 agent, %llu frames: frames/s |\n|---|---|---|---|\n",
        streams, fps, seconds, static_cast<unsigned long long>(frames));
    for (const Keys* k : {static_cast<const Keys*>(nullptr), &keys}) {
      const Paced p = paced(k, streams, fps, seconds);
      const double rate = flat_out(k, frames);
      std::printf("| %s | %llu / %llu, %llu, %llu | %.2f / %.2f / %.2f / %.2f | %.0f |\n",
                  k ? "CURVE" : "plain", static_cast<unsigned long long>(p.received),
                  static_cast<unsigned long long>(p.sent), static_cast<unsigned long long>(p.lost),
                  static_cast<unsigned long long>(p.dropped), percentile(p.latency_ms, 0.5),
                  percentile(p.latency_ms, 0.95), percentile(p.latency_ms, 0.99),
                  percentile(p.latency_ms, 1.0), rate);
      std::fflush(stdout);
    }
    fs::remove_all(keys.root);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "net_throughput: %s\n", e.what());
    return 1;
  }
  return 0;
}
