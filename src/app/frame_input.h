#pragma once
// What a command reads frames from, whichever form it takes: a session folder
// (spec §3), vendors' recording files (.mkv, .bag; one per camera), or a
// folder that holds such recordings. inspect, calibrate, process, validate and
// monitor all open their input through here, so each takes every form.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/recording_flags.h"
#include "io/frame_source.h"
#include "io/session.h"

namespace breathcam::app {

struct FrameInputOptions {
  bool load_ir = false;     ///< attach IR images (calibrate: the board is found in them)
  bool load_color = false;  ///< attach colour images (sessions only)
};

struct FrameInput {
  std::string label;                    ///< for messages: the folder, or the files
  std::optional<Session> session;       ///< a session folder (its roi, notes, reference)
  std::vector<std::string> recordings;  ///< else the recording files, in camera order
  RecordingSessionOptions recording;    ///< how they are read together
  std::vector<CameraInfo> cameras;      ///< names and intrinsics, in the frames' camera order
  std::optional<Reference> reference;   ///< session.json's folder or the recordings' reference.json
  FrameInputOptions options;
  /// The recordings as opened to learn their cameras, handed to the first
  /// open_frames (a bag's opening reads every depth message's header).
  mutable std::unique_ptr<FrameSource> opened;
};

/// True when `dir` is a session folder or a folder holding recordings.
bool is_frame_input_dir(const std::string& dir);

/// Opens `inputs`: one session folder, one folder of recordings (its .mkv and
/// .bag files, sorted by name), or recording files. Recording flags are
/// refused for a session. Errors name `command` and what was wrong.
FrameInput open_frame_input(const std::vector<std::string>& inputs, const RecordingFlags& flags,
                            const std::string& command, const FrameInputOptions& options = {});

/// The input's frames from the start, with the images `options` asked for.
std::unique_ptr<FrameSource> open_frames(const FrameInput& input);

}  // namespace breathcam::app
