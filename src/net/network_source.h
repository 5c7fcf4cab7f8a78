#pragma once
/// Frames from capture agents (breathcam capture) as one FrameSource, for
/// record, monitor and calibrate (--subscribe): the server side of
/// docs/network.md.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "io/frame_source.h"
#include "net/curve_keys.h"

namespace breathcam::net {

struct NetworkSourceOptions {
  int cameras = 0;          ///< cameras to wait for (0: one per endpoint)
  double wait_s = 30;       ///< for every camera's first frame (longer: Error)
  double reorder_s = 0.25;  ///< a frame waits at most this long for other cameras' earlier ones
  double idle_end_s = 0;    ///< the stream ends when no frame came for this long (0: never)
  double duration_s = 0;    ///< …or this long after the first frame (0: never)
  /// Polled while waiting; true ends the stream (SIGINT, say).
  std::function<bool()> stop;
  /// Put every frame on the server's clock (net/clock_sync.h: each agent's
  /// offset measured at the start and every clock_refresh_s, a line through
  /// the last estimates for drift); false: the agents' own clocks.
  bool server_clock = false;
  double clock_refresh_s = 5;
  /// CURVE (docs/network.md, "Security"): this server's keys, every
  /// endpoint's agent in known_agents; frames and clock exchanges encrypted.
  /// nullopt: none (loopback only; the command checks).
  std::optional<CurveKeys> curve;
};

/// Connects to every endpoint and waits for each camera's first frame, which
/// names it and gives its intrinsics (cameras in name order).
/// next() then blocks until a frame or the end of the stream. Frames come in
/// capture-time order across cameras: each is held until no other camera
/// can still send an earlier one (that camera has a later one queued, or
/// its next cannot be captured that early: its usual interval after its
/// last, less 3 σ of its intervals' scatter, 1 ms to a quarter of the
/// interval), at most reorder_s. (A camera whose interval shrinks by more
/// than that at once may have a frame given out after a later one of
/// another camera; each camera's own frames are always in order, and the
/// volume stage needs no more.)
/// Frame::index counts each camera's frames given out. Frames lost on the way, an agent that
/// restarted (and its frames at times already given out, skipped), and bad
/// messages are in warnings(). Times are the agents' clocks, or with
/// server_clock the server's; an agent that restarts has its clock measured
/// again before its new frames are given out. When a camera never came, the
/// Error names any agent that refused this server's keys.
std::unique_ptr<FrameSource> open_network_source(const std::vector<std::string>& endpoints,
                                                 const NetworkSourceOptions& options = {});

/// Per camera, what the link saw: for summaries.
struct NetworkCameraCount {
  std::string camera;
  uint64_t received = 0, lost = 0;
  int runs = 0;
  /// server_clock: the agent clock's latest offset to the server's (agent −
  /// server), its uncertainty, and its drift (the fitted line's slope, ppm).
  double clock_offset_s = 0, clock_uncertainty_s = 0, clock_drift_ppm = 0;
  int clock_estimates = 0;
};
/// The counts of a source that open_network_source made (empty for any other).
std::vector<NetworkCameraCount> network_counts(const FrameSource& source);
/// A camera's clock offset as summaries and notes give it:
/// "+0.250123 s ± 0.25 ms, drift +100 ppm".
std::string clock_text(const NetworkCameraCount& c);

}  // namespace breathcam::net
