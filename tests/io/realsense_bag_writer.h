#pragma once
// For the bag reader's tests: writes small ROS bags in the RealSense
// Viewer's topic layout with librosbag, from synthetic frames whose pixel
// values are known.
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Float32.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace breathcam::test {

/// One synthetic image: its header stamp and the raw value at pixel (u, v),
/// value(u, v) = base + u + 7·v, with 0 (no measurement) on the first row.
struct SyntheticImage {
  uint32_t sec = 0, nsec = 0;
  uint16_t base = 0;
  uint16_t value(int u, int v) const {
    return v == 0 ? 0 : static_cast<uint16_t>(base + u + 7 * v);
  }
};

struct SyntheticBag {
  int width = 8, height = 6;
  std::vector<SyntheticImage> depth;  ///< written in this order, record times increasing
  std::string depth_encoding = "mono16";
  bool big_endian = false;  ///< depth pixels' byte order (RealSense writes little-endian)
  std::optional<float> depth_units = 0.001f;  ///< nullopt: no Depth Units topic
  std::vector<SyntheticImage> ir;             ///< Infrared_1, mono8 (value & 0xff)
  int info_width = 0, info_height = 0;        ///< camera_info's size; 0: the images'
  std::string distortion_model = "Brown Conrady";
  std::vector<double> distortion = {0, 0, 0, 0, 0};
  std::string sensor = "/device_0/sensor_0";  ///< the depth sensor's topics' start
  bool with_depth = true;                     ///< false: a colour stream only
  bool with_camera_info = true;
  /// Bytes after which librosbag starts a new chunk (small: a chunk per frame).
  uint32_t chunk_threshold = 768 * 1024;
};

inline sensor_msgs::Image synthetic_image(const SyntheticImage& s, int w, int h,
                                          const std::string& encoding, bool big_endian = false) {
  sensor_msgs::Image img;
  img.header.stamp = ros::Time(s.sec, s.nsec);
  img.width = w;
  img.height = h;
  img.encoding = encoding;
  img.is_bigendian = big_endian ? 1 : 0;
  const int bytes = encoding == "mono8" ? 1 : encoding == "rgb8" ? 3 : 2;
  img.step = w * bytes;
  img.data.resize(static_cast<size_t>(img.step) * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const uint16_t x = s.value(u, v);
      uint8_t* p = &img.data[static_cast<size_t>(v) * img.step + u * bytes];
      for (int b = 0; b < bytes; ++b)
        p[b] = bytes == 2 ? ((b == 0) != big_endian ? x & 0xff : x >> 8) : x & 0xff;
    }
  return img;
}

/// Writes `b` to `path` as the RealSense Viewer lays a recording out.
inline void write_synthetic_bag(const std::string& path, const SyntheticBag& b) {
  rosbag::Bag bag;
  bag.open(path, rosbag::bagmode::Write);
  bag.setCompression(rosbag::compression::LZ4);
  bag.setChunkThreshold(b.chunk_threshold);
  const ros::Time start(0, 1);
  const std::string stream = b.with_depth ? b.sensor + "/Depth_0" : "/device_0/sensor_1/Color_0";
  sensor_msgs::CameraInfo info;
  info.width = b.info_width ? b.info_width : b.width;
  info.height = b.info_height ? b.info_height : b.height;
  info.distortion_model = b.distortion_model;
  info.D = b.distortion;
  info.K = {400.5, 0, 3.25, 0, 401.25, 2.75, 0, 0, 1};
  if (b.with_camera_info) bag.write(stream + "/info/camera_info", start, info);
  if (b.depth_units) {
    std_msgs::Float32 units;
    units.data = *b.depth_units;
    bag.write(b.sensor + "/option/Depth Units/value", start, units);
  }
  for (size_t k = 0; k < b.depth.size(); ++k) {
    const ros::Time record(0, 1000 + 1000 * k);
    const std::string enc = b.with_depth ? b.depth_encoding : "rgb8";
    bag.write(stream + "/image/data", record,
              synthetic_image(b.depth[k], b.width, b.height, enc, b.big_endian));
    if (k < b.ir.size())
      bag.write(b.sensor + "/Infrared_1/image/data", record,
                synthetic_image(b.ir[k], b.width, b.height, "mono8"));
  }
  bag.close();
}

}  // namespace breathcam::test
