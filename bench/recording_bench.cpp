// Reading speed of vendors' recordings (issue 14: a depth stream decoded at
// ≥ 10× the camera's frame rate on one core). An Azure Kinect NFOV
// recording written in the recorder's layout (640 × 576 depth and IR, 30 fps),
// then read whole, frame by frame, as `import` and `process` read it.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "io/frame_memory.h"
#include "io/mkv_recording.h"
#include "io/mkv_test_writer.h"

namespace breathcam {
namespace {

namespace fs = std::filesystem;

const std::string& mkv_file(bool ir) {
  static std::string paths[2];
  std::string& path = paths[ir];
  if (!path.empty()) return path;
  std::ifstream c(fs::path(BREATHCAM_FIXTURES_DIR) / "azure-kinect" / "calibration.json");
  std::stringstream calibration;
  calibration << c.rdbuf();
  path = (fs::temp_directory_path() / (ir ? "breathcam_bench_ir.mkv" : "breathcam_bench.mkv"))
             .string();
  std::vector<test::MkvTrack> tracks{{"DEPTH"}};
  if (ir) tracks.push_back({"IR"});
  std::vector<test::MkvPacket> packets;
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> depth(500, 3000);
  for (int k = 0; k < 60; ++k) {
    std::vector<uint16_t> v(640 * 576);
    for (auto& x : v) x = static_cast<uint16_t>(depth(rng));
    packets.push_back({0, k * 33333, v});
    if (ir) packets.push_back({1, k * 33333, v});
  }
  test::write_test_mkv(path, tracks, packets, calibration.str());
  return path;
}

// As breathcam's main() does first (io/frame_memory.h).
const bool kHeapPolicy = (keep_frames_on_heap(), true);

void read_all(benchmark::State& state, bool ir) {
  const std::string& path = mkv_file(ir);
  int64_t frames = 0;
  for (auto _ : state) {
    RecordingOptions o;
    o.load_ir = ir;
    auto src = open_mkv_recording(path, o);
    while (auto f = src->next()) {
      benchmark::DoNotOptimize(f->depth.mm.data());
      ++frames;
    }
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}

void BM_MkvDepth(benchmark::State& state) {
  read_all(state, false);
}
void BM_MkvDepthAndIr(benchmark::State& state) {
  read_all(state, true);
}
BENCHMARK(BM_MkvDepth)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MkvDepthAndIr)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace breathcam
