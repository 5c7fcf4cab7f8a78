#pragma once
/// Each camera computer has its own clock. A capture agent answers clock
/// requests (ClockResponder); the server estimates the agent clock's offset
/// to its own by request–reply exchanges, as NTP does (measure_clock_offset),
/// and puts every frame on its own time base (docs/network.md, "Clocks").
/// The agent's responder listens on its --publish port + 1.
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "net/curve_keys.h"

namespace breathcam::net {

/// Agent side: answers on `endpoint` (ZeroMQ REP) with the camera's name and
/// now(), the clock its frames are stamped with, in seconds (nullopt: not
/// running yet; the server asks again). Answers from a thread of its own.
/// With curve, as the agent's frames: encrypted, only authorised servers
/// answered, each let in or refused told to log (from another thread).
class ClockResponder {
 public:
  ClockResponder(const std::string& endpoint, std::string camera,
                 std::function<std::optional<double>()> now,
                 const std::optional<CurveKeys>& curve = std::nullopt,
                 std::function<void(const std::string&)> log = {});
  ~ClockResponder();
  ClockResponder(const ClockResponder&) = delete;
  ClockResponder& operator=(const ClockResponder&) = delete;
  std::string endpoint() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// An agent clock against the server's: agent time = server time + offset_s.
struct ClockOffset {
  std::string camera;
  double offset_s = 0;
  double uncertainty_s = 0;  ///< half the round trip of the exchange used: |error| ≤ this
  double server_t_s = 0;     ///< when it was measured (the server's clock)
  int exchanges = 0;         ///< answered
};

/// Up to `exchanges` rounds with the responder at `endpoint`: t0 (server
/// sends), t1 (agent's clock), t2 (server receives); offset t1 − (t0 + t2)/2
/// from the round with the shortest round trip, whose half bounds its error.
/// nullopt when no round was answered within timeout_s each. With curve,
/// as a CURVE client of the agent (one handshake, then every round on it).
std::optional<ClockOffset> measure_clock_offset(const std::string& endpoint, int exchanges,
                                                double timeout_s,
                                                const std::function<double()>& server_now,
                                                const CurveClient* curve = nullptr);

/// The responder's endpoint for an agent publishing at `publish_endpoint`
/// (tcp://HOST:PORT → tcp://HOST:PORT+1); Error when it names no TCP port.
std::string clock_endpoint(const std::string& publish_endpoint);

}  // namespace breathcam::net
