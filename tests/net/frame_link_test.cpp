// The capture agents' wire format and transport (net/), on loopback.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <thread>

#include "io/error.h"
#include "net/clock_sync.h"
#include "net/frame_link.h"
#include "net/frame_wire.h"
#include "net/network_source.h"

using namespace breathcam;
using namespace breathcam::net;

namespace {

WireFrame test_frame(uint64_t seq, bool ir, int bits = 8) {
  WireFrame f;
  f.camera = "cam0";
  f.run = "run-a";
  f.seq = seq;
  f.t_s = 12.345678901 + seq / 30.0;
  f.intrinsics.width = 6;
  f.intrinsics.height = 4;
  f.intrinsics.fx = 365.5;
  f.intrinsics.fy = 366.25;
  f.intrinsics.cx = 2.5;
  f.intrinsics.cy = 1.75;
  f.intrinsics.distortion = std::vector<double>{0.1, -0.02, 0.001, 0.0005, 0.003};
  f.depth.width = 6;
  f.depth.height = 4;
  for (int i = 0; i < 24; ++i) f.depth.mm.push_back(static_cast<uint16_t>(1000 + 257 * i + seq));
  if (ir) {
    GreyImage g;
    g.width = 6;
    g.height = 4;
    g.bits = bits;
    for (int i = 0; i < 24; ++i)
      g.values.push_back(static_cast<uint16_t>(bits == 8 ? (7 * i) & 0xff : 40000 + 301 * i));
    f.ir = g;
  }
  return f;
}

void expect_same(const WireFrame& a, const WireFrame& b) {
  EXPECT_EQ(a.camera, b.camera);
  EXPECT_EQ(a.run, b.run);
  EXPECT_EQ(a.seq, b.seq);
  EXPECT_EQ(a.t_s, b.t_s);  // exactly: JSON numbers keep a double's 17 digits
  EXPECT_EQ(a.intrinsics.width, b.intrinsics.width);
  EXPECT_EQ(a.intrinsics.fx, b.intrinsics.fx);
  EXPECT_EQ(a.intrinsics.cy, b.intrinsics.cy);
  EXPECT_EQ(a.intrinsics.distortion, b.intrinsics.distortion);
  EXPECT_EQ(a.depth.mm, b.depth.mm);
  ASSERT_EQ(a.ir.has_value(), b.ir.has_value());
  if (a.ir) {
    EXPECT_EQ(a.ir->bits, b.ir->bits);
    EXPECT_EQ(a.ir->values, b.ir->values);
  }
}

void expect_error(const std::vector<std::string>& parts, const std::string& what) {
  try {
    decode_frame(parts, "tcp://127.0.0.1:1");
    ADD_FAILURE() << "no error, expected " << what;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tcp://127.0.0.1:1"), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(FrameWire, RoundTripsDepthIrAndIntrinsicsExactly) {
  for (const WireFrame& f : {test_frame(0, false), test_frame(7, true, 8), test_frame(9, true, 16)})
    expect_same(f, decode_frame(encode_frame(f), "test"));
  // Little-endian depth on the wire, whatever the machine.
  const std::vector<std::string> p = encode_frame(test_frame(0, false));
  EXPECT_EQ(static_cast<uint8_t>(p[2][0]), 1000 & 0xff);
  EXPECT_EQ(static_cast<uint8_t>(p[2][1]), 1000 >> 8);
}

TEST(FrameWire, BadMessagesAreClearErrors) {
  const std::vector<std::string> good = encode_frame(test_frame(3, true));
  auto with = [&](size_t k, std::string v) {
    std::vector<std::string> p = good;
    p[k] = std::move(v);
    return p;
  };
  expect_error({good[0], good[1]}, "3 or 4 parts");
  expect_error(with(0, "other.topic"), "not a breathcam frame");
  expect_error(with(1, "{not json"), "not JSON");
  auto header_with = [&](const std::string& key, const nlohmann::json& v) {
    nlohmann::json h = nlohmann::json::parse(good[1]);
    h[nlohmann::json::json_pointer(key)] = v;
    return with(1, h.dump());
  };
  expect_error(header_with("/version", 2), "wire format version 2");
  expect_error(header_with("/seq", "x"), "frame header");
  expect_error(header_with("/ir/bits", 12), "IR of 12 bits");
  expect_error(header_with("/depth/width", 7), "but intrinsics 6×4");
  expect_error(with(2, good[2].substr(2)), "depth part of 46 bytes, expected 48");
  expect_error(with(3, good[3] + "x"), "IR part of 25 bytes, expected 24");
  expect_error({good[0], good[1], good[2]}, "announces IR");
}

TEST(FrameLink, LoopbackDeliversEveryFrameAndCountsGapsAndRestarts) {
  FramePublisher pub("tcp://127.0.0.1:*");
  ASSERT_NE(pub.endpoint().find("tcp://127.0.0.1:"), std::string::npos);
  FrameSubscriber sub({pub.endpoint()});
  ASSERT_TRUE(pub.wait_for_subscriber(10));
  // Frames 0–9, then 13–14 (three never sent: lost), then a new run from 0.
  std::vector<WireFrame> sent;
  for (uint64_t s : {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 13, 14}) sent.push_back(test_frame(s, s % 2));
  for (uint64_t s : {0, 1}) {
    sent.push_back(test_frame(s, false));
    sent.back().run = "run-b";
  }
  for (const WireFrame& f : sent) EXPECT_TRUE(pub.send(f));
  for (const WireFrame& f : sent) {
    const std::optional<WireFrame> got = sub.receive(10);
    ASSERT_TRUE(got);
    expect_same(f, *got);
  }
  EXPECT_FALSE(sub.receive(0.05));
  ASSERT_EQ(sub.stats().size(), 1u);
  EXPECT_EQ(sub.stats()[0].received, sent.size());
  EXPECT_EQ(sub.stats()[0].lost, 3u);
  EXPECT_EQ(sub.stats()[0].runs, 2);
  const std::vector<std::string> ev = sub.take_events();
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0], "cam0: 3 frames lost (10–12)");
  EXPECT_NE(ev[1].find("cam0: its agent restarted (run run-b"), std::string::npos) << ev[1];
  EXPECT_EQ(pub.sent(), sent.size());
  EXPECT_EQ(pub.dropped(), 0u);
}

TEST(FrameLink, ASlowSubscriberMakesThePublisherDropNotBlock) {
  PublisherOptions o;
  o.queue_frames = 4;
  FramePublisher pub("tcp://127.0.0.1:*", o);
  FrameSubscriber sub({pub.endpoint()});
  ASSERT_TRUE(pub.wait_for_subscriber(10));
  // Nobody reads: the queues (the publisher's 4, the subscriber's, the
  // kernel's) fill, and then send returns false at once.
  WireFrame big = test_frame(0, false);
  big.intrinsics.width = big.depth.width = 512;
  big.intrinsics.height = big.depth.height = 424;
  big.depth.mm.assign(512 * 424, 1234);
  int dropped = 0;
  for (uint64_t s = 0; s < 2000 && dropped == 0; ++s) {
    big.seq = s;
    dropped += !pub.send(big);
  }
  EXPECT_GT(dropped, 0);
  EXPECT_EQ(pub.dropped(), static_cast<uint64_t>(dropped));
}

TEST(FrameLink, BadEndpointsAreErrors) {
  EXPECT_THROW(FramePublisher("tcp://nowhere:x"), Error);
  EXPECT_THROW(FrameSubscriber({}), Error);
}

TEST(NetworkSource, CamerasInNameOrderFramesInTimeOrderStaleTimesSkipped) {
  FramePublisher pa("tcp://127.0.0.1:*"), pb("tcp://127.0.0.1:*");
  std::thread agents([&] {
    ASSERT_TRUE(pa.wait_for_subscriber(10));
    ASSERT_TRUE(pb.wait_for_subscriber(10));
    // "cam1" speaks first; its frames at 0.5, 1.5, …, cam0's at 0, 1, 2, ….
    for (uint64_t k = 0; k < 4; ++k) {
      WireFrame b = test_frame(k, false);
      b.camera = "cam1";
      b.t_s = k + 0.5;
      pb.send(b);
      WireFrame a = test_frame(k, false);
      a.t_s = k;
      pa.send(a);
    }
    // cam0's agent restarts with its clock behind: frames at times given out are skipped.
    WireFrame a = test_frame(0, false);
    a.run = "run-z";
    a.t_s = 1.0;
    pa.send(a);
    a.seq = 1;
    a.t_s = 9.0;
    pa.send(a);
  });
  NetworkSourceOptions o;
  o.idle_end_s = 1;
  std::unique_ptr<FrameSource> src = open_network_source({pa.endpoint(), pb.endpoint()}, o);
  ASSERT_EQ(src->cameras().size(), 2u);
  EXPECT_EQ(src->cameras()[0].name, "cam0");
  EXPECT_EQ(src->cameras()[1].name, "cam1");
  std::vector<std::pair<int, double>> got;
  while (std::optional<Frame> f = src->next()) got.emplace_back(f->camera, f->t_s);
  agents.join();
  const std::vector<std::pair<int, double>> want = {{0, 0},   {1, 0.5}, {0, 1},   {1, 1.5}, {0, 2},
                                                    {1, 2.5}, {0, 3},   {1, 3.5}, {0, 9}};
  EXPECT_EQ(got, want);
  bool restart = false, skipped = false;
  for (const std::string& w : src->warnings()) {
    restart = restart || w.find("cam0: its agent restarted") != std::string::npos;
    skipped =
        skipped || w.find("cam0: frames at times already given out skipped") != std::string::npos;
  }
  EXPECT_TRUE(restart);
  EXPECT_TRUE(skipped);
}

// A frame goes out as soon as no other camera can still send an earlier one:
// cam1's frame at 4.5 s does not wait for cam0's next (5 s), which cannot be
// earlier than 4 + 3/4 of cam0's 1 s interval. (reorder_s is a minute here:
// only that rule can let it out.)
TEST(NetworkSource, AFrameGoesOutOnceNoEarlierOneCanCome) {
  FramePublisher pa("tcp://127.0.0.1:*"), pb("tcp://127.0.0.1:*");
  std::atomic<bool> out_45{false}, sent_5{false};
  std::thread agents([&] {
    ASSERT_TRUE(pa.wait_for_subscriber(10));
    ASSERT_TRUE(pb.wait_for_subscriber(10));
    for (uint64_t k = 0; k < 5; ++k) {
      WireFrame a = test_frame(k, false);
      a.t_s = k;
      pa.send(a);
      WireFrame b = test_frame(k, false);
      b.camera = "cam1";
      b.t_s = k + 0.5;
      pb.send(b);
    }
    for (int i = 0; i < 400 && !out_45; ++i)  // 4 s at most (the stream's idle end is later)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    sent_5 = true;
    WireFrame a = test_frame(5, false);
    a.t_s = 5;
    pa.send(a);
  });
  NetworkSourceOptions o;
  o.reorder_s = 60;
  o.idle_end_s = 5;
  std::unique_ptr<FrameSource> src = open_network_source({pa.endpoint(), pb.endpoint()}, o);
  std::vector<double> got;
  bool before_5 = false;
  while (std::optional<Frame> f = src->next()) {
    got.push_back(f->t_s);
    if (f->t_s == 4.5) before_5 = !sent_5, out_45 = true;
  }
  agents.join();
  EXPECT_TRUE(before_5) << "cam1's 4.5 s frame waited for cam0's next";
  EXPECT_EQ(got, (std::vector<double>{0, 0.5, 1, 1.5, 2, 2.5, 3, 3.5, 4, 4.5, 5}));
}

TEST(NetworkSource, ASlowConsumerIsNotIdle) {
  // A caller busy longer than idle_end_s between frames (a slow disk) gets
  // every frame: the frames waiting are not an idle stream.
  FramePublisher pub("tcp://127.0.0.1:*");
  std::thread agent([&] {
    ASSERT_TRUE(pub.wait_for_subscriber(10));
    for (uint64_t k = 0; k < 6; ++k) pub.send(test_frame(k, false));
  });
  NetworkSourceOptions o;
  o.idle_end_s = 0.3;
  std::unique_ptr<FrameSource> src = open_network_source({pub.endpoint()}, o);
  int frames = 0;
  while (src->next()) {
    ++frames;
    std::this_thread::sleep_for(std::chrono::milliseconds(frames < 6 ? 500 : 0));
  }
  agent.join();
  EXPECT_EQ(frames, 6);
}

TEST(NetworkSource, NoAgentIsAClearError) {
  NetworkSourceOptions o;
  o.wait_s = 0.3;
  try {
    open_network_source({"tcp://127.0.0.1:9"}, o);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("0 of 1 cameras sent a frame"), std::string::npos)
        << e.what();
  }
}

namespace {
double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// An agent at PORT (frames) and PORT + 1 (its clock, reading now()), as capture binds them.
struct ClockedAgent {
  std::unique_ptr<FramePublisher> pub;
  std::unique_ptr<ClockResponder> clock;
};
ClockedAgent clocked_agent(const std::function<double()>& now) {
  ClockedAgent a;
  for (int attempt = 0; !a.clock && attempt < 20; ++attempt) {
    a.pub = std::make_unique<FramePublisher>("tcp://127.0.0.1:*");
    try {
      a.clock = std::make_unique<ClockResponder>(clock_endpoint(a.pub->endpoint()), "cam0",
                                                 [now] { return std::optional(now()); });
    } catch (const Error&) {
    }
  }
  return a;
}

// Frames 0, 1, … from a thread every period_ms, each stamped by now() after
// before(k, frame) (a new run, a clock step), into a network source on the
// server's clock: when each left (the server's clock), and the times given out.
struct ServerClockRun {
  std::vector<double> sent_s, got_s;
  std::unique_ptr<FrameSource> source;
};
ServerClockRun run_on_server_clock(const ClockedAgent& a, const std::function<double()>& now,
                                   int frames, int period_ms, double refresh_s,
                                   const std::function<void(uint64_t, WireFrame&)>& before) {
  ServerClockRun r;
  std::thread agent([&] {
    ASSERT_TRUE(a.pub->wait_for_subscriber(10));
    for (uint64_t k = 0; k < static_cast<uint64_t>(frames); ++k) {
      WireFrame f = test_frame(k, false);
      before(k, f);
      r.sent_s.push_back(steady_s());
      f.t_s = now();
      a.pub->send(f);
      std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
    }
  });
  NetworkSourceOptions o;
  o.idle_end_s = 1;
  o.server_clock = true;
  o.clock_refresh_s = refresh_s;
  r.source = open_network_source({a.pub->endpoint()}, o);
  while (std::optional<Frame> f = r.source->next()) r.got_s.push_back(f->t_s);
  agent.join();
  return r;
}
}  // namespace

TEST(ClockSync, AShiftedDriftingAgentClockIsMeasuredWithin2ms) {
  // The agent's clock: 250 ms ahead of the server's and 100 ppm fast.
  const double shift = 0.25, drift = 100e-6, origin = steady_s();
  auto agent_now = [&] { return origin + shift + (steady_s() - origin) * (1 + drift); };
  ClockResponder responder("tcp://127.0.0.1:*", "cam0", [&] { return std::optional(agent_now()); });
  const std::optional<ClockOffset> o = measure_clock_offset(responder.endpoint(), 8, 2, steady_s);
  ASSERT_TRUE(o);
  EXPECT_EQ(o->camera, "cam0");
  EXPECT_EQ(o->exchanges, 8);
  const double truth = shift + (o->server_t_s - origin) * drift;
  EXPECT_NEAR(o->offset_s, truth, 2e-3);
  EXPECT_LE(std::abs(o->offset_s - truth), o->uncertainty_s + 1e-6);  // within its own bound
  EXPECT_EQ(clock_endpoint("tcp://10.0.0.7:5555"), "tcp://10.0.0.7:5556");
  EXPECT_THROW(clock_endpoint("ipc:///tmp/x"), Error);
  // A responder that is not running yet answers without a time: no estimate.
  ClockResponder idle("tcp://127.0.0.1:*", "cam1", [] { return std::optional<double>(); });
  EXPECT_FALSE(measure_clock_offset(idle.endpoint(), 2, 0.5, steady_s));
}

TEST(NetworkSource, FramesOnTheServersClockFromAShiftedDriftingAgent) {
  const double shift = 0.25, drift = 100e-6, origin = steady_s();
  auto agent_now = [&] { return origin + shift + (steady_s() - origin) * (1 + drift); };
  const ClockedAgent a = clocked_agent(agent_now);
  ASSERT_TRUE(a.clock);
  const ServerClockRun r =
      run_on_server_clock(a, agent_now, 30, 100, 0.5, [](uint64_t, WireFrame&) {});
  ASSERT_EQ(r.got_s.size(), r.sent_s.size());
  for (size_t k = 0; k < r.got_s.size(); ++k) EXPECT_NEAR(r.got_s[k], r.sent_s[k], 2e-3) << k;
  const std::vector<NetworkCameraCount> c = network_counts(*r.source);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_GE(c[0].clock_estimates, 3);
  EXPECT_NEAR(c[0].clock_offset_s, shift, 2e-3);
}

TEST(NetworkSource, ARestartedAgentsNewClockIsMeasuredAgain) {
  // The agent's clock counts from its start, as a replaying capture's does:
  // after the restart it reads 5 s less than before.
  std::atomic<double> shift{100.0};
  auto agent_now = [&] { return steady_s() + shift.load(); };
  const ClockedAgent a = clocked_agent(agent_now);
  ASSERT_TRUE(a.clock);
  // Refreshed only after a minute: only the start's and the restart's measurements count.
  const ServerClockRun r =
      run_on_server_clock(a, agent_now, 20, 50, 60, [&](uint64_t k, WireFrame& f) {
        f.seq = k % 10;
        if (k >= 10) f.run = "run-b";
        if (k == 10) shift = 95.0;  // the new run's clock
      });
  // Every frame, on both sides of the restart, at the time it left.
  ASSERT_EQ(r.got_s.size(), r.sent_s.size());
  for (size_t k = 0; k < r.got_s.size(); ++k) EXPECT_NEAR(r.got_s[k], r.sent_s[k], 2e-3) << k;
  const FrameSource* src = r.source.get();
  bool remeasured = false;
  for (const std::string& w : src->warnings())
    remeasured = remeasured || w == "cam0: its restarted agent's clock measured again";
  EXPECT_TRUE(remeasured);
  EXPECT_NEAR(network_counts(*src)[0].clock_offset_s, 95.0, 2e-3);
}
