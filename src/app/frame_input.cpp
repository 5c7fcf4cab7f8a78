#include "app/frame_input.h"

#include <algorithm>
#include <filesystem>

#include "io/error.h"

namespace fs = std::filesystem;

namespace breathcam::app {

namespace {

std::vector<std::string> recordings_in(const fs::path& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && is_recording_file(e.path().string()))
      files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

bool is_frame_input_dir(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  return fs::exists(fs::path(dir) / "session.json") || !recordings_in(dir).empty();
}

FrameInput open_frame_input(const std::vector<std::string>& inputs, const RecordingFlags& flags,
                            const std::string& command, const FrameInputOptions& options) {
  if (inputs.empty()) throw Error(command + ": no input given");
  FrameInput in;
  in.options = options;
  const bool one_dir = inputs.size() == 1 && fs::is_directory(inputs[0]);
  if (one_dir && fs::exists(fs::path(inputs[0]) / "session.json")) {
    if (!flags.cameras.empty() || !flags.offsets.empty())
      throw Error(command + ": --camera and --offset are for recordings, not a session folder");
    in.label = inputs[0];
    in.session = open_session(inputs[0]);
    for (const SessionCamera& c : in.session->cameras) in.cameras.push_back({c.name, c.intrinsics});
    in.reference = in.session->reference;
    return in;
  }
  if (one_dir) {
    in.recordings = recordings_in(inputs[0]);
    if (in.recordings.empty())
      throw Error(inputs[0] +
                  ": neither a session (no session.json) nor a folder of recordings "
                  "(no .mkv or .bag file)");
    in.label = inputs[0];
    const fs::path ref = fs::path(inputs[0]) / "reference.json";
    if (fs::exists(ref)) in.reference = read_reference(ref.string());
  } else {
    for (const std::string& p : inputs)
      if (fs::is_directory(p) || !is_recording_file(p))
        throw Error(command + ": " + p +
                    (fs::is_directory(p) ? " is a folder: give one session folder, or recording "
                                           "files (.mkv, .bag) only, one per camera"
                                         : " is not a recording breathcam reads (.mkv, .bag)"));
    in.recordings = inputs;
    for (const std::string& p : inputs) in.label += (in.label.empty() ? "" : " ") + p;
  }
  in.recording = recording_options(flags);
  in.recording.load_ir = options.load_ir;
  in.opened = open_recordings(in.recordings, in.recording);
  in.cameras = in.opened->cameras();
  return in;
}

std::unique_ptr<FrameSource> open_frames(const FrameInput& in) {
  if (in.session) {
    SessionSourceOptions so;
    so.load_ir = in.options.load_ir;
    so.load_color = in.options.load_color;
    return open_session_source(*in.session, so);
  }
  if (in.opened) return std::move(in.opened);
  return open_recordings(in.recordings, in.recording);
}

}  // namespace breathcam::app
