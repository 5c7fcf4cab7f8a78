#pragma once
// The flags of commands that take vendors' recordings (import, process):
// camera names and clock offsets, as io/recording_session.h takes them.
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "io/recording_session.h"

namespace breathcam::app {

struct RecordingFlags {
  std::vector<std::string> cameras;  ///< --camera NAME, one per recording
  std::vector<std::string> offsets;  ///< --offset CAM=SECONDS
};

void add_recording_flags(CLI::App* cmd, RecordingFlags& flags);

/// The flags as options; a malformed --offset is an Error.
RecordingSessionOptions recording_options(const RecordingFlags& flags);

/// True when every input is a recording file (.mkv, .bag) rather than a
/// session folder.
bool are_recordings(const std::vector<std::string>& inputs);

}  // namespace breathcam::app
