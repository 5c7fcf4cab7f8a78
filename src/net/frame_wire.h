#pragma once
/// The frames a capture agent sends to a server (docs/network.md, "Wire
/// format", version 1): one ZeroMQ multipart message a frame, encoded and
/// decoded here as plain byte strings, so that nothing outside net/ sees
/// ZeroMQ.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "io/types.h"

namespace breathcam::net {

/// The wire format's version; a receiver refuses any other.
constexpr int kWireVersion = 1;
/// The first part of every frame message (the subscription topic).
constexpr const char* kFrameTopic = "breathcam.frame.v1";

struct WireFrame {
  std::string camera;  ///< the camera's name (a session's camera folder)
  /// The agent's run: a new value each time an agent starts, so that a
  /// receiver tells a restart (sequence from 0 again) from lost frames.
  std::string run;
  uint64_t seq = 0;  ///< 0, 1, 2, … within a run; a gap is frames lost
  double t_s = 0;    ///< capture time, s, on the agent's clock
  Intrinsics intrinsics;
  DepthImage depth;             ///< mm; its size is intrinsics' size
  std::optional<GreyImage> ir;  ///< IR, pixel-aligned with depth, when the camera has it
};

/// The message's parts: topic, JSON header, depth (uint16 little-endian mm,
/// row-major), and IR when present (8-bit: a byte a pixel; 16: uint16 LE).
std::vector<std::string> encode_frame(const WireFrame& frame);

/// Parses a message; a bad one (wrong topic or version, a header that does
/// not parse, an image of the wrong size) is an Error naming `from` and what
/// is wrong.
WireFrame decode_frame(const std::vector<std::string>& parts, const std::string& from);

}  // namespace breathcam::net
