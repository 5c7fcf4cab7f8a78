// Volume speed: frames rendered beforehand, then only the processing is timed.
#include <benchmark/benchmark.h>

#include "sim/presets.h"
#include "sim/simulation.h"
#include "volume/heightfield_volume.h"

namespace breathcam {
namespace {

struct Recording {
  std::vector<CameraInfo> cameras;
  std::vector<Frame> frames;
  Rig rig;
  Roi roi;
};

Recording make_recording(int cameras, sim::SensorKind sensor) {
  sim::PresetOptions o;
  o.experiments = {1};
  o.duration_s = 2;
  o.rig.cameras = cameras;
  o.rig.sensor = sensor;
  const sim::Preset p = sim::make_preset("paper-table1", o);
  const sim::SimulatedSession s(p.sessions[1].spec);
  Recording rec;
  rec.cameras = s.cameras();
  for (auto src = s.frame_source(); auto f = src->next();) rec.frames.push_back(std::move(*f));
  rec.rig = s.true_rig(p.board);
  rec.roi = sim::hand_roi(p.sessions[1].spec.scene.phantom);
  return rec;
}

const Recording& paper_recording() {
  static const Recording r = make_recording(2, sim::SensorKind::KinectV2);
  return r;
}

// Two 512×424 depth frames in (one a camera), one volume sample out.
void BM_HeightfieldPerSample(benchmark::State& state) {
  const Recording& r = paper_recording();
  HeightfieldVolume hv(r.cameras, r.rig, r.roi);
  size_t i = 0;
  int64_t samples = 0;
  for (auto _ : state) {
    // Frames are replayed with times shifted by whole recordings, so they stay in order.
    const size_t n = r.frames.size();
    for (int k = 0; k < 2; ++k, ++i) {
      Frame f = r.frames[i % n];
      f.t_s += 10.0 * static_cast<double>(i / n);
      samples += static_cast<int64_t>(hv.push(f).size());
    }
  }
  state.counters["samples"] = static_cast<double>(samples);
}
BENCHMARK(BM_HeightfieldPerSample)->Unit(benchmark::kMillisecond);

// How the cost grows: N cameras of one sensor kind, one volume sample per
// frame of the reference camera (so N frames in a sample).
void BM_HeightfieldScaling(benchmark::State& state) {
  const int cameras = static_cast<int>(state.range(0));
  const auto sensor = state.range(1) ? sim::SensorKind::AzureKinectNfov : sim::SensorKind::KinectV2;
  const Recording r = make_recording(cameras, sensor);
  HeightfieldVolume hv(r.cameras, r.rig, r.roi);
  size_t i = 0;
  for (auto _ : state) {
    const size_t n = r.frames.size();
    for (int k = 0; k < cameras; ++k, ++i) {
      Frame f = r.frames[i % n];
      f.t_s += 10.0 * static_cast<double>(i / n);
      benchmark::DoNotOptimize(hv.push(f));
    }
  }
  state.SetLabel(std::to_string(cameras) + (state.range(1) ? " × 640×576" : " × 512×424"));
}
BENCHMARK(BM_HeightfieldScaling)
    ->ArgsProduct({{1, 2, 3, 4}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(150);

}  // namespace
}  // namespace breathcam
