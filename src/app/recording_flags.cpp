#include "app/recording_flags.h"

#include <filesystem>

#include "io/error.h"

namespace breathcam::app {

void add_recording_flags(CLI::App* cmd, RecordingFlags& f) {
  cmd->add_option("--camera", f.cameras,
                  "Recordings only: camera names, one per recording in order (default: each "
                  "file's name)");
  cmd->add_option("--offset", f.offsets,
                  "Recordings only: CAM=SECONDS added to a camera's clock after the recordings "
                  "are aligned by their first frames (repeatable)");
}

RecordingSessionOptions recording_options(const RecordingFlags& f) {
  RecordingSessionOptions o;
  o.camera_names = f.cameras;
  for (const std::string& s : f.offsets) {
    const size_t eq = s.find('=');
    double v = 0;
    size_t used = 0;
    try {
      if (eq != std::string::npos) v = std::stod(s.substr(eq + 1), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (eq == std::string::npos || eq == 0 || used == 0 || used != s.size() - eq - 1)
      throw Error("--offset \"" + s + "\": expected CAMERA=SECONDS, e.g. cam1=0.033");
    o.offsets_s[s.substr(0, eq)] = v;
  }
  return o;
}

bool are_recordings(const std::vector<std::string>& inputs) {
  if (inputs.empty()) return false;
  for (const std::string& p : inputs)
    if (std::filesystem::is_directory(p) || !is_recording_file(p)) return false;
  return true;
}

}  // namespace breathcam::app
