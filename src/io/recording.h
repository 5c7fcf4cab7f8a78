#pragma once
/// What the readers of vendors' recording files share: one file is one
/// camera's stream, read as a FrameSource with a single camera.
///   MKV (Azure Kinect / Orbbec Femto, k4arecorder): io/mkv_recording.h
///   ROS bag (RealSense Viewer, rs-record):           io/bag_recording.h
/// Frame::t_s is the device's own timestamp in seconds, as the file gives it
/// (not yet shifted to a session's clock: io/recording_session.h does that
/// for several recordings together). Frame::index counts the depth frames
/// read, from 0.
#include <string>

namespace breathcam {

struct RecordingOptions {
  /// The camera's name in the session; empty: the file's name without its
  /// extension.
  std::string camera_name;
  bool load_ir = true;  ///< attach the IR image to each frame when the file has one
};

/// The file's name without its folder and extension ("a/cam0.mkv" → "cam0").
std::string recording_stem(const std::string& path);

}  // namespace breathcam
