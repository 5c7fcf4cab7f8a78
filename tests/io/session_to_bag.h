#pragma once
// One camera of a session directory written as a RealSense-layout ROS bag
// (tests/io/realsense_bag_writer.h), for round trips through the bag reader
// (io/bag_recording.h): the tool tests/io/session_to_bag.cpp and
// tests/io/bag_recording_test.cpp.
//
// Written: /device_0/sensor_0/Depth_0/info/camera_info (the intrinsics: K,
// distortion "Brown Conrady" with D all zero when there is none, D as it
// stands for 4 or 5 coefficients, "rational_polynomial" for 8), the Depth
// Units option 0.001 (so the millimetres pass unchanged), one mono16 image a
// depth frame, and, when the camera has IR, its IR images on Infrared_1
// (mono8 or mono16 by the PNG's bits) with the depth frame's stamp.
//
// Clock: each image's header stamp is the frame's session time to the
// nanosecond (sec, nsec), the index's 9 decimals exactly. The bag reader's
// session (io/recording_session.h) puts a recording's first frame at 0 s, so
// `--offset CAMERA=T` with T the camera's first time in depth.txt gives the
// session's times back, to the bit (checked here for every frame before
// anything is written).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "io/error.h"
#include "io/frame_source.h"
#include "io/realsense_bag_writer.h"
#include "io/session.h"

namespace breathcam::test {

struct SessionBag {
  int frames = 0;          ///< depth frames written
  int ir_frames = 0;       ///< of which with an IR image
  double first_t_s = 0;    ///< the first frame's session time: the --offset that gives it back
  std::string first_text;  ///< the same as the index writes it ("%.9f")
};

namespace detail {

inline std::string nine_decimals(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9f", t);
  return buf;
}

// The shortest decimal that reads back as t.
inline std::string shortest(double t) {
  char buf[64];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, t);
    if (std::strtod(buf, nullptr) == t) break;
  }
  return buf;
}

// A session time as the header stamp (sec, nsec) of its 9-decimal form.
inline ros::Time bag_stamp(double t, const std::string& where) {
  if (!(t >= 0) || t >= 4294967296.0)
    fail(where,
         "time " + nine_decimals(t) + " s does not fit a ROS stamp (unsigned 32-bit seconds)");
  const std::string text = nine_decimals(t);
  const size_t dot = text.find('.');
  return ros::Time(static_cast<uint32_t>(std::strtoull(text.substr(0, dot).c_str(), nullptr, 10)),
                   static_cast<uint32_t>(std::strtoul(text.substr(dot + 1).c_str(), nullptr, 10)));
}

// What the bag reader and io/recording_session.cpp make of a stamp: the
// reader's secs + nsecs / 1e9, shifted by the first frame's and the offset,
// put on the index's 9-decimal grid (recording_session.cpp's on_index_grid).
inline double read_back(const ros::Time& stamp, const ros::Time& first, double offset_s) {
  const auto device = [](const ros::Time& s) {
    return static_cast<double>(s.sec) + static_cast<double>(s.nsec) / 1e9;
  };
  const double shift = -device(first) + offset_s;
  return std::strtod(nine_decimals(device(stamp) + shift).c_str(), nullptr);
}

}  // namespace detail

/// Writes camera `camera` of the session at `session_dir` to `bag_path` (as
/// the header comment describes). Errors (breathcam::Error, naming the file
/// and line): no such camera, a distortion the bag reader has no model for
/// (12 or 14 coefficients), a time the stamps cannot give back exactly, a
/// bad image, a bag that cannot be written (no partial file is left).
inline SessionBag session_to_bag(const std::string& session_dir, const std::string& camera,
                                 const std::string& bag_path) {
  const Session s = open_session(session_dir);
  Session one = s;
  one.cameras.clear();
  std::string names;
  for (const SessionCamera& c : s.cameras) {
    if (c.name == camera) one.cameras.push_back(c);
    names += (names.empty() ? "" : ", ") + c.name;
  }
  if (one.cameras.empty())
    fail(session_dir, "no camera \"" + camera + "\" (its cameras: " + names + ")");
  const SessionCamera& cam = one.cameras.front();
  const Intrinsics& in = cam.intrinsics;

  std::string model = "Brown Conrady";
  std::vector<double> d(5, 0.0);
  if (in.distortion) {
    const size_t n = in.distortion->size();
    if (n != 4 && n != 5 && n != 8)
      fail(cam.folder + "/intrinsic.json",
           "distortion of " + std::to_string(n) +
               " coefficients: the bag reader has no model for it (4 or 5: Brown Conrady, 8: "
               "rational_polynomial)");
    d = *in.distortion;
    if (n == 8) model = "rational_polynomial";
  }

  const std::string index = cam.folder + "/depth.txt";
  std::vector<ros::Time> stamps;
  for (const IndexEntry& e : cam.depth) {
    const std::string where = index + ":" + std::to_string(e.line);
    stamps.push_back(detail::bag_stamp(e.t_s, where));
    const double back = detail::read_back(stamps.back(), stamps.front(), cam.depth.front().t_s);
    if (back != e.t_s)
      fail(where, "time " + detail::shortest(e.t_s) +
                      " s is not on the nanosecond grid of a bag's stamps: it would be read "
                      "back as " +
                      detail::nine_decimals(back) + " s");
  }

  SessionBag out;
  out.first_t_s = cam.depth.front().t_s;
  out.first_text = detail::nine_decimals(out.first_t_s);
  try {
    const std::string sensor = "/device_0/sensor_0";
    RealSenseBagWriter bag(bag_path, 768 * 1024, sensor, sensor + "/Depth_0");
    bag.camera_info(camera_info_message(in.width, in.height, in.fx, in.fy, in.cx, in.cy, model, d));
    bag.depth_units(0.001f);
    SessionSourceOptions o;
    o.load_ir = true;
    auto src = open_session_source(one, o);
    while (auto f = src->next()) {
      const ros::Time& stamp = stamps.at(static_cast<size_t>(f->index));
      // Record time: since the recording's start, as librealsense writes it.
      ros::Time record;
      record.fromNSec(1000 + (stamp.toNSec() - stamps.front().toNSec()));
      const DepthImage& depth = f->depth;
      bag.image(record, image_message(stamp, depth.width, depth.height, "mono16", false,
                                      [&](int u, int v) { return depth.at(u, v); }));
      if (f->ir) {
        const GreyImage& ir = *f->ir;
        bag.ir(record, image_message(stamp, ir.width, ir.height, ir.bits == 8 ? "mono8" : "mono16",
                                     false, [&](int u, int v) {
                                       return ir.values[static_cast<size_t>(v) * ir.width + u];
                                     }));
        ++out.ir_frames;
      }
      ++out.frames;
    }
    bag.close();
  } catch (const std::exception& e) {
    std::error_code ignored;
    std::filesystem::remove(bag_path, ignored);
    if (dynamic_cast<const Error*>(&e)) throw;
    fail(bag_path, std::string("cannot be written: ") + e.what());
  }
  return out;
}

}  // namespace breathcam::test
