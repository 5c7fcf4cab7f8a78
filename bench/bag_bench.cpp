// Reading speed of RealSense bags (io/bag_recording.h), one thread: depth
// frames decoded per second, open included.
//   BM_BagFixture: the librealsense fixture (2 frames of 640×480, lz4).
//   BM_BagReplay300: 300 frames (10 s at 30 fps) written once with librosbag
//     in the RealSense layout, lz4, rosbag's default 768 KiB chunks, from the
//     fixture's two real depth images in turn (so they compress as real depth
//     does), in the temporary folder for the run.
#include <benchmark/benchmark.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Float32.h>

#include <cstring>
#include <filesystem>

#include "io/bag_recording.h"

namespace breathcam {
namespace {

const std::string kFixture =
    std::string(BREATHCAM_FIXTURES_DIR) + "/realsense/single_depth_color_640x480.bag";

int64_t read_all(const std::string& path) {
  auto src = open_bag_recording(path);
  int64_t n = 0;
  while (auto f = src->next()) {
    benchmark::DoNotOptimize(f->depth.mm.data());
    ++n;
  }
  return n;
}

const std::string& replay_bag() {
  static const std::string path = [] {
    const std::string p =
        (std::filesystem::temp_directory_path() / "breathcam_bag_bench_replay300.bag").string();
    auto src = open_bag_recording(kFixture);
    std::vector<Frame> real;
    while (auto f = src->next()) real.push_back(std::move(*f));
    const Intrinsics& in = src->cameras()[0].intrinsics;
    rosbag::Bag bag;
    bag.open(p, rosbag::bagmode::Write);
    bag.setCompression(rosbag::compression::LZ4);
    sensor_msgs::CameraInfo info;
    info.width = in.width;
    info.height = in.height;
    info.distortion_model = "Brown Conrady";
    info.D = {0, 0, 0, 0, 0};
    info.K = {in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1};
    bag.write("/device_0/sensor_0/Depth_0/info/camera_info", ros::Time(0, 1), info);
    std_msgs::Float32 units;
    units.data = 0.001f;
    bag.write("/device_0/sensor_0/option/Depth Units/value", ros::Time(0, 1), units);
    for (int k = 0; k < 300; ++k) {
      const DepthImage& d = real[k % real.size()].depth;
      sensor_msgs::Image img;
      img.header.stamp = ros::Time(100.0 + k / 30.0);
      img.width = d.width;
      img.height = d.height;
      img.encoding = "mono16";
      img.step = 2 * d.width;
      img.data.resize(d.mm.size() * 2);
      std::memcpy(img.data.data(), d.mm.data(), img.data.size());
      bag.write("/device_0/sensor_0/Depth_0/image/data", ros::Time(1.0 + k / 30.0), img);
    }
    bag.close();
    return p;
  }();
  static const struct Remove {
    ~Remove() { std::filesystem::remove(path); }
  } remove_at_exit;
  return path;
}

void run(benchmark::State& state, const std::string& path) {
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("absent: " + path).c_str());
    return;
  }
  int64_t frames = 0;
  for (auto _ : state) frames += read_all(path);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}

void BM_BagFixture(benchmark::State& state) {
  run(state, kFixture);
}
BENCHMARK(BM_BagFixture)->Unit(benchmark::kMillisecond);

void BM_BagReplay300(benchmark::State& state) {
  if (!std::filesystem::exists(kFixture)) {
    state.SkipWithError(("absent: " + kFixture).c_str());
    return;
  }
  run(state, replay_bag());
}
BENCHMARK(BM_BagReplay300)->Unit(benchmark::kMillisecond);

// The open alone: every depth message's header read, checked and sorted.
void BM_BagReplay300OpenOnly(benchmark::State& state) {
  if (!std::filesystem::exists(kFixture)) {
    state.SkipWithError(("absent: " + kFixture).c_str());
    return;
  }
  const std::string& p = replay_bag();
  for (auto _ : state) benchmark::DoNotOptimize(open_bag_recording(p)->size_hint());
}
BENCHMARK(BM_BagReplay300OpenOnly)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace breathcam
