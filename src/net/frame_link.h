#pragma once
/// The transport between capture agents and a server: ZeroMQ publish /
/// subscribe (docs/network.md). An agent binds and publishes; a server
/// connects to every agent and subscribes. ZeroMQ reconnects by itself, so an
/// agent or a server that restarts is picked up again. ZeroMQ stays inside
/// net/ (pimpl).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "net/curve_keys.h"
#include "net/frame_wire.h"

namespace breathcam::net {

struct PublisherOptions {
  /// Frames queued for each subscriber before the agent drops frames rather
  /// than wait (ZeroMQ's send high-water mark): 2 s at 30 fps.
  int queue_frames = 60;
  /// CURVE (docs/network.md, "Security"): the agent's keys; only the servers
  /// in curve->authorized are let in (a ZAP handler), the frames encrypted.
  /// nullopt: no encryption (loopback only; the command checks).
  std::optional<CurveKeys> curve;
  /// With curve: each server let in or refused, and each failed handshake,
  /// as a sentence, called from another thread.
  std::function<void(const std::string&)> log;
};

class FramePublisher {
 public:
  /// Binds `endpoint`, e.g. tcp://127.0.0.1:5555 (port * or 0: any free
  /// port). Error when it cannot.
  explicit FramePublisher(const std::string& endpoint, const PublisherOptions& options = {});
  ~FramePublisher();
  FramePublisher(const FramePublisher&) = delete;
  FramePublisher& operator=(const FramePublisher&) = delete;

  /// The endpoint as bound (the port filled in).
  std::string endpoint() const;
  /// Subscribers connected now.
  int subscribers();
  /// Waits up to timeout_s for `count` subscribers; true when they are there.
  bool wait_for_subscriber(double timeout_s, int count = 1);
  /// Sends without ever blocking the caller: false (and counted) when a
  /// subscriber's queue is full and the frame was dropped.
  bool send(const WireFrame& frame);
  uint64_t sent() const;
  uint64_t dropped() const;
  /// Connections refused (with curve: a key not authorised).
  uint64_t refused() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What a subscriber has seen of one camera.
struct LinkCameraStats {
  std::string camera;
  uint64_t received = 0;
  uint64_t lost = 0;  ///< sequence numbers skipped within a run
  int runs = 0;       ///< agent runs seen (a restart adds one)
};

class FrameSubscriber {
 public:
  /// Connects to every endpoint (agents' --publish addresses). With curve,
  /// encrypted, as a CURVE client of each agent (its key in known_agents).
  explicit FrameSubscriber(const std::vector<std::string>& endpoints,
                           const std::optional<CurveKeys>& curve = std::nullopt);
  ~FrameSubscriber();
  FrameSubscriber(const FrameSubscriber&) = delete;
  FrameSubscriber& operator=(const FrameSubscriber&) = delete;

  /// The next frame, or nullopt when none came within timeout_s. A message
  /// that does not decode is counted, noted in events() and skipped.
  std::optional<WireFrame> receive(double timeout_s);
  /// Per camera, in the order first seen.
  const std::vector<LinkCameraStats>& stats() const;
  uint64_t bad_messages() const;
  /// What happened since the last call (frames lost, an agent restarted, a
  /// bad message), each a line naming the camera; cleared by the call.
  std::vector<std::string> take_events();
  /// Every handshake that failed so far (an agent that refused this
  /// server's key, or does not encrypt), one sentence per endpoint and kind.
  std::vector<std::string> link_problems();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace breathcam::net
