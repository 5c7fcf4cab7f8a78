#pragma once
// Internal to io: the ROS messages of RealSense bags, decoded from their
// serialized bytes (io/detail/bag_messages.h) by the ROS message headers
// (libsensor-msgs-dev), which stay in the .cpp.
#include <cstdint>
#include <string>
#include <vector>

#include "io/detail/bag_messages.h"
#include "io/types.h"

namespace breathcam::detail {

/// The ROS message types the bag reader decodes.
enum class RosType { Image, CameraInfo, Float32 };

/// Throws Error naming the file unless `topic` holds `type` (its name and the
/// md5 of its definition, so that the field layout is the one decoded).
void check_type(const BagTopic& topic, RosType type, const std::string& path);

/// A sensor_msgs/Image's fields; its pixels stay in the message's bytes.
struct RosImage {
  int64_t stamp_ns = 0;  ///< header stamp, ns
  double t_s = 0;        ///< header stamp as rospy's to_sec gives it: secs + nsecs / 1e9
  uint32_t height = 0, width = 0;
  uint32_t step = 0;  ///< bytes per row
  std::string encoding;
  bool big_endian = false;
  uint32_t data_len = 0;            ///< bytes of pixels
  const uint8_t* pixels = nullptr;  ///< into the bytes decoded
};

/// Throws Error naming the file and `what` when the bytes do not hold one.
RosImage decode_image(const std::vector<uint8_t>& bytes, const std::string& path,
                      const std::string& what);

/// sensor_msgs/CameraInfo as intrinsics: fx = K[0], fy = K[4], cx = K[2],
/// cy = K[5], width, height; the distortion mapped to OpenCV's form as
/// io/bag_recording.h describes (Error for a model that does not map).
Intrinsics decode_camera_info(const std::vector<uint8_t>& bytes, const std::string& path,
                              const std::string& what);

/// std_msgs/Float32's value.
float decode_float32(const std::vector<uint8_t>& bytes, const std::string& path,
                     const std::string& what);

}  // namespace breathcam::detail
