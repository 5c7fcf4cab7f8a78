#pragma once
/// Reader of RealSense recordings: ROS bag 2.0 files as the RealSense Viewer
/// and rs-record write them, one camera's depth stream as a FrameSource.
///
/// What is read (topics found by pattern, not by fixed device numbers; the
/// lowest-numbered Depth stream of the file when it has several, with a
/// warning):
///   /device_D/sensor_S/Depth_N/image/data        sensor_msgs/Image, Z16
///       ("mono16" or "16UC1"), the depth frames
///   /device_D/sensor_S/Depth_N/info/camera_info  sensor_msgs/CameraInfo: the
///       intrinsics, fx = K[0], fy = K[4], cx = K[2], cy = K[5], width, height
///   /device_D/sensor_S/option/Depth Units/value  std_msgs/Float32, metres per
///       depth unit (first value; absent: 0.001 m with a warning)
///   /device_D/sensor_S/Infrared_N/image/data     sensor_msgs/Image ("mono8"
///       or "mono16"), the lowest N of the same sensor, when options.load_ir
///
/// Units: depth becomes breathcam's millimetres, round(value × units × 1000)
/// (values pass unchanged when the units are float 0.001, as RealSense
/// writes them; a value beyond 65 535 mm becomes 0, no measurement, with a
/// warning). IR passes unchanged (8 or 16 bits).
///
/// Clock: Frame::t_s is each depth image's header stamp in seconds, as the
/// file gives it. librealsense writes there the frame's own timestamp (the
/// camera's hardware clock, or the host-synchronised "global time", by the
/// recording's timestamp domain), the instant of the exposure. The bag's
/// record time is left out: it is the host's clock when the recorder received
/// the frame, relative to the start of the recording (pauses taken out), so
/// it carries USB and host-scheduling delays.
/// Frames come out in header-stamp order: out-of-order frames are sorted and
/// frames whose stamp equals an earlier frame's to the nanosecond are dropped
/// (the first recorded is kept), each with one warning saying how many.
/// Frame::index counts the frames handed out, from 0; camera is 0.
///
/// IR: each depth frame gets the IR image whose header stamp is nearest to
/// its own (the earlier on a tie), if that is within half the median depth
/// frame interval (any distance when the file has one depth frame) and the
/// image has the depth's size; else no IR. On D400 cameras the IR stream that
/// depth is computed from (Infrared 1) normally carries the depth's stamps.
///
/// Distortion (camera_info's distortion_model and D, librealsense's names):
/// all D zero, or "None": none. "Brown Conrady" (librealsense's forward
/// model, which is OpenCV's) and ROS's "plumb_bob" with 5 (or 4) coefficients:
/// k1, k2, p1, p2, k3 in OpenCV's order as they stand; ROS's
/// "rational_polynomial" with 8: likewise. "Modified Brown Conrady" and
/// "Inverse Brown Conrady" with non-zero coefficients apply the tangential
/// terms to the radially distorted point (and the inverse one is read two
/// ways by librealsense's versions), which no OpenCV coefficient set
/// reproduces, so such a file is refused, as are the fisheye models
/// ("Ftheta", "Kannala Brandt4") and any other.
///
/// Not read: colour, the IMU, metadata topics, other options, extrinsics
/// (tf), the stream-info records.
///
/// Errors (breathcam::Error naming the file): missing or not a bag; no depth
/// topic (the message lists the topics the file has); no camera_info; a depth
/// encoding other than Z16 (named); a depth image whose size disagrees with
/// camera_info (the frame named). A file cut short (its index, which is
/// written last, missing, so rosbag cannot open it) is read up to its last
/// complete chunk, with a warning saying where it ends (byte, frames, time);
/// cut before its first complete depth frame, it is an error.
#include <memory>
#include <string>

#include "io/frame_source.h"
#include "io/recording.h"

namespace breathcam {

/// Opens a RealSense ROS bag for reading as one camera's frames. Checks the
/// whole file's depth messages (their stamps, sizes and encodings) before the
/// first frame; images are decoded as next() reaches them. size_hint() is the
/// number of depth frames that will come out (duplicates dropped).
std::unique_ptr<FrameSource> open_bag_recording(const std::string& path,
                                                const RecordingOptions& options = {});

}  // namespace breathcam
