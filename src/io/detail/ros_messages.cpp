#include "io/detail/ros_messages.h"

#include <ros/serialization.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Float32.h>
#include <std_msgs/Header.h>

#include <algorithm>
#include <cctype>
#include <optional>
#include <sstream>

#include "io/error.h"

namespace breathcam::detail {

namespace {

namespace ser = ros::serialization;

ser::IStream stream(const std::vector<uint8_t>& bytes) {
  return ser::IStream(const_cast<uint8_t*>(bytes.data()), static_cast<uint32_t>(bytes.size()));
}

template <class T>
T decode(const std::vector<uint8_t>& bytes, const std::string& path, const std::string& what) {
  T msg;
  try {
    ser::IStream s = stream(bytes);
    ser::deserialize(s, msg);
  } catch (const std::exception& e) {
    fail(path, what + " does not decode as " + ros::message_traits::DataType<T>::value() + ": " +
                   e.what());
  }
  return msg;
}

template <class T>
void check(const BagTopic& t, const std::string& path) {
  const std::string want = ros::message_traits::DataType<T>::value();
  const std::string md5 = ros::message_traits::MD5Sum<T>::value();
  if (t.datatype != want || (t.md5sum != md5 && t.md5sum != "*"))
    fail(path, "topic " + t.name + " holds " + t.datatype + " (md5 " + t.md5sum + "), expected " +
                   want + " (md5 " + md5 + ")");
}

std::string lower_words(std::string s) {
  for (char& c : s)
    c = c == '_' ? ' ' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// camera_info's distortion in OpenCV's form, as io/bag_recording.h describes.
std::optional<std::vector<double>> opencv_distortion(const sensor_msgs::CameraInfo& ci,
                                                     const std::string& path) {
  const std::string model = lower_words(ci.distortion_model);
  const std::vector<double> d(ci.D.begin(), ci.D.end());
  if (model == "none" || std::all_of(d.begin(), d.end(), [](double x) { return x == 0; }))
    return std::nullopt;
  // librealsense's forward Brown-Conrady is OpenCV's: radial k1, k2, k3 =
  // coeffs[0], [1], [4], tangential p1, p2 = coeffs[2], [3] on the undistorted point.
  if ((model == "brown conrady" || model == "plumb bob") && (d.size() == 4 || d.size() == 5))
    return d;
  if (model == "rational polynomial" && d.size() == 8) return d;
  std::ostringstream coeffs;
  for (size_t i = 0; i < d.size(); ++i) coeffs << (i ? ", " : "") << d[i];
  std::string why = "has no OpenCV equivalent";
  if (model == "modified brown conrady" || model == "inverse brown conrady")
    why =
        "applies the tangential terms to the radially distorted point, which no OpenCV "
        "coefficients reproduce";
  fail(path, "depth camera_info: distortion model \"" + ci.distortion_model + "\" with " +
                 std::to_string(d.size()) + " coefficients [" + coeffs.str() + "] " + why +
                 "; not read");
}

}  // namespace

void check_type(const BagTopic& topic, RosType type, const std::string& path) {
  switch (type) {
    case RosType::Image:
      return check<sensor_msgs::Image>(topic, path);
    case RosType::CameraInfo:
      return check<sensor_msgs::CameraInfo>(topic, path);
    case RosType::Float32:
      return check<std_msgs::Float32>(topic, path);
  }
}

// sensor_msgs/Image in its field order up to the pixel array, which is left
// where it is (a copy of 600 kB per frame saved).
RosImage decode_image(const std::vector<uint8_t>& bytes, const std::string& path,
                      const std::string& what) {
  RosImage h;
  try {
    ser::IStream s = stream(bytes);
    std_msgs::Header header;
    uint8_t big_endian = 0;
    ser::deserialize(s, header);
    ser::deserialize(s, h.height);
    ser::deserialize(s, h.width);
    ser::deserialize(s, h.encoding);
    ser::deserialize(s, big_endian);
    ser::deserialize(s, h.step);
    ser::deserialize(s, h.data_len);
    h.pixels = s.advance(h.data_len);
    h.big_endian = big_endian != 0;
    h.stamp_ns = int64_t{header.stamp.sec} * 1000000000 + header.stamp.nsec;
    h.t_s = static_cast<double>(header.stamp.sec) + static_cast<double>(header.stamp.nsec) / 1e9;
  } catch (const std::exception& e) {
    fail(path, what + " does not decode as sensor_msgs/Image: " + e.what());
  }
  return h;
}

Intrinsics decode_camera_info(const std::vector<uint8_t>& bytes, const std::string& path,
                              const std::string& what) {
  const auto ci = decode<sensor_msgs::CameraInfo>(bytes, path, what);
  Intrinsics in;
  in.width = static_cast<int>(ci.width);
  in.height = static_cast<int>(ci.height);
  in.fx = ci.K[0];
  in.fy = ci.K[4];
  in.cx = ci.K[2];
  in.cy = ci.K[5];
  if (in.width <= 0 || in.height <= 0 || !(in.fx > 0) || !(in.fy > 0))
    fail(path, what + ": no usable intrinsics (" + std::to_string(in.width) + "×" +
                   std::to_string(in.height) + ", fx " + std::to_string(in.fx) + ", fy " +
                   std::to_string(in.fy) + ")");
  in.distortion = opencv_distortion(ci, path);
  return in;
}

float decode_float32(const std::vector<uint8_t>& bytes, const std::string& path,
                     const std::string& what) {
  return decode<std_msgs::Float32>(bytes, path, what).data;
}

}  // namespace breathcam::detail
