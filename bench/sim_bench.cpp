// Simulator speed: one 512×424 depth frame of the paper's scene, single thread.
#include <benchmark/benchmark.h>

#include "io/png.h"
#include "sim/presets.h"
#include "sim/sensor.h"
#include "sim/simulation.h"

namespace breathcam::sim {
namespace {

const SimulatedSession& paper_session() {
  static const SimulatedSession s = [] {
    PresetOptions o;
    o.experiments = {1};
    o.duration_s = 10;
    return SimulatedSession(make_preset("paper-table1", o).sessions.at(1).spec);
  }();
  return s;
}

// The whole frame: torso pose for the frame's instant, rasterisation, sensor model.
void BM_RenderDepthFrame(benchmark::State& state) {
  const SimulatedSession& s = paper_session();
  int64_t i = 0;
  for (auto _ : state) {
    Frame f = s.render(static_cast<int>(i % 2), (i / 2) % 200);
    benchmark::DoNotOptimize(f.depth.mm.data());
    ++i;
  }
  state.counters["ms_per_frame"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-3,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RenderDepthFrame)->Unit(benchmark::kMillisecond);

// The parts: exact depth only, and the sensor model alone.
void BM_RenderClean(benchmark::State& state) {
  const SimulatedSession& s = paper_session();
  DepthRender r;
  double t = 0;
  for (auto _ : state) {
    s.render_clean(0, t, r);
    benchmark::DoNotOptimize(r.z.data());
    t += 1 / 30.0;
  }
}
BENCHMARK(BM_RenderClean)->Unit(benchmark::kMillisecond);

void BM_SensorModel(benchmark::State& state) {
  const SimulatedSession& s = paper_session();
  DepthRender r;
  s.render_clean(0, 1.0, r);
  const SimCamera& cam = s.spec().cameras[0];
  uint64_t seed = 1;
  for (auto _ : state) {
    DepthImage d = apply_sensor(r, cam.intrinsics, cam.sensor, {}, seed++);
    benchmark::DoNotOptimize(d.mm.data());
  }
}
BENCHMARK(BM_SensorModel)->Unit(benchmark::kMillisecond);

// Writing a frame to disk as a session PNG (zlib level 1), for the cost of `simulate`.
void BM_EncodeDepthPng(benchmark::State& state) {
  const Frame f = paper_session().render(0, 10);
  const std::string path = "/tmp/breathcam_bench_depth.png";
  for (auto _ : state) write_depth_png(path, f.depth, 1);
}
BENCHMARK(BM_EncodeDepthPng)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace breathcam::sim
