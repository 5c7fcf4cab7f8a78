#pragma once
// For the bag reader's tests: writes small ROS bags in the RealSense
// Viewer's topic layout with librosbag, from synthetic frames whose pixel
// values are known; its message building and RealSenseBagWriter also write
// a session's camera as a bag (tests/io/session_to_bag.h).
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Float32.h>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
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

/// A sensor_msgs/Image stamped `stamp`: "mono8" one byte a pixel (value &
/// 0xff), "rgb8" three, any other encoding two (16 bits, little-endian unless
/// big_endian), pixel (u, v) from value(u, v).
template <class Value>
sensor_msgs::Image image_message(const ros::Time& stamp, int w, int h, const std::string& encoding,
                                 bool big_endian, Value&& value) {
  sensor_msgs::Image img;
  img.header.stamp = stamp;
  img.width = w;
  img.height = h;
  img.encoding = encoding;
  img.is_bigendian = big_endian ? 1 : 0;
  const int bytes = encoding == "mono8" ? 1 : encoding == "rgb8" ? 3 : 2;
  img.step = w * bytes;
  img.data.resize(static_cast<size_t>(img.step) * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const uint16_t x = value(u, v);
      uint8_t* p = &img.data[static_cast<size_t>(v) * img.step + u * bytes];
      for (int b = 0; b < bytes; ++b)
        p[b] = bytes == 2 ? ((b == 0) != big_endian ? x & 0xff : x >> 8) : x & 0xff;
    }
  return img;
}

inline sensor_msgs::Image synthetic_image(const SyntheticImage& s, int w, int h,
                                          const std::string& encoding, bool big_endian = false) {
  return image_message(ros::Time(s.sec, s.nsec), w, h, encoding, big_endian,
                       [&](int u, int v) { return s.value(u, v); });
}

/// A camera_info as librealsense writes it: size, K and the distortion (D).
inline sensor_msgs::CameraInfo camera_info_message(int w, int h, double fx, double fy, double cx,
                                                   double cy, const std::string& distortion_model,
                                                   const std::vector<double>& distortion) {
  sensor_msgs::CameraInfo info;
  info.width = w;
  info.height = h;
  info.distortion_model = distortion_model;
  info.D = distortion;
  info.K = {fx, 0, cx, 0, fy, cy, 0, 0, 1};
  return info;
}

/// A bag being written in the RealSense Viewer's layout (lz4 chunks): one
/// sensor's options and Infrared_1 under `sensor`, the image stream's
/// camera_info and images under `stream` (e.g. sensor + "/Depth_0").
class RealSenseBagWriter {
 public:
  RealSenseBagWriter(const std::string& path, uint32_t chunk_threshold, std::string sensor,
                     std::string stream)
      : sensor_(std::move(sensor)), stream_(std::move(stream)) {
    bag_.open(path, rosbag::bagmode::Write);
    bag_.setCompression(rosbag::compression::LZ4);
    bag_.setChunkThreshold(chunk_threshold);
  }
  /// The record time of the stream-description messages (camera_info, options).
  static ros::Time start() { return ros::Time(0, 1); }
  void camera_info(const sensor_msgs::CameraInfo& info) {
    bag_.write(stream_ + "/info/camera_info", start(), info);
  }
  void depth_units(float metres) {
    std_msgs::Float32 units;
    units.data = metres;
    bag_.write(sensor_ + "/option/Depth Units/value", start(), units);
  }
  void image(const ros::Time& record, const sensor_msgs::Image& img) {
    bag_.write(stream_ + "/image/data", record, img);
  }
  void ir(const ros::Time& record, const sensor_msgs::Image& img) {
    bag_.write(sensor_ + "/Infrared_1/image/data", record, img);
  }
  /// Writes the index; without it the file is cut short.
  void close() { bag_.close(); }

 private:
  rosbag::Bag bag_;
  std::string sensor_, stream_;
};

/// Writes `b` to `path` as the RealSense Viewer lays a recording out.
inline void write_synthetic_bag(const std::string& path, const SyntheticBag& b) {
  RealSenseBagWriter bag(path, b.chunk_threshold, b.sensor,
                         b.with_depth ? b.sensor + "/Depth_0" : "/device_0/sensor_1/Color_0");
  if (b.with_camera_info)
    bag.camera_info(camera_info_message(b.info_width ? b.info_width : b.width,
                                        b.info_height ? b.info_height : b.height, 400.5, 401.25,
                                        3.25, 2.75, b.distortion_model, b.distortion));
  if (b.depth_units) bag.depth_units(*b.depth_units);
  for (size_t k = 0; k < b.depth.size(); ++k) {
    const ros::Time record(0, 1000 + 1000 * k);
    const std::string enc = b.with_depth ? b.depth_encoding : "rgb8";
    bag.image(record, synthetic_image(b.depth[k], b.width, b.height, enc, b.big_endian));
    if (k < b.ir.size()) bag.ir(record, synthetic_image(b.ir[k], b.width, b.height, "mono8"));
  }
  bag.close();
}

}  // namespace breathcam::test
