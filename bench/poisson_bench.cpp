// Method `poisson`, one volume sample from two Kinect v2 frames, against the
// plain Open3D chain (EstimateNormals + OrientNormalsConsistentTangentPlane +
// CreateFromPointCloudPoisson) on the same cropped cloud. Single thread.
#include <benchmark/benchmark.h>

#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/utility/Logging.h>

#include "sim/presets.h"
#include "sim/simulation.h"
#include "surface/depth_to_points.h"
#include "surface/threads.h"
#include "volume/frame_sync.h"
#include "volume/poisson_volume.h"

namespace breathcam {
namespace {

struct Recording {
  sim::Preset preset;
  std::vector<CameraInfo> cameras;
  Rig rig;
  Roi roi;
  std::vector<FrameSet> sets;
};

const Recording& recording() {
  static const Recording r = [] {
    sim::PresetOptions o;
    o.experiments = {1};
    o.duration_s = 1.0;
    Recording rec{sim::make_preset("paper-table1", o), {}, {}, {}, {}};
    const sim::SimulatedSession s(rec.preset.sessions[1].spec);
    rec.cameras = s.cameras();
    rec.rig = s.true_rig(rec.preset.board);
    rec.roi = sim::hand_roi(rec.preset.sessions[1].spec.scene.phantom);
    FrameSync sync(2, {"cam0", "cam1"});
    for (auto src = s.frame_source(); auto f = src->next();)
      for (auto& set : sync.push(std::make_shared<const Frame>(std::move(*f))))
        rec.sets.push_back(std::move(set));
    return rec;
  }();
  return r;
}

void BM_PoissonMethod(benchmark::State& state) {
  set_surface_threads_for_this_thread(1);
  const Recording& r = recording();
  PoissonVolumeOptions o;
  o.poisson.depth = static_cast<int>(state.range(0));
  const PoissonVolume pv(r.cameras, r.rig, r.roi, o);
  size_t k = 0;
  PoissonSample::Timings sum;
  for (auto _ : state) {
    const PoissonSample s = pv.compute(r.sets[k++ % r.sets.size()]);
    benchmark::DoNotOptimize(s.sample.volume_ml);
    sum.points += s.seconds.points, sum.outliers += s.seconds.outliers;
    sum.normals += s.seconds.normals, sum.poisson += s.seconds.poisson;
    sum.closing += s.seconds.closing;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["points_ms"] = 1000 * sum.points / n;
  state.counters["sor_ms"] = 1000 * sum.outliers / n;
  state.counters["normals_ms"] = 1000 * sum.normals / n;
  state.counters["poisson_ms"] = 1000 * sum.poisson / n;
  state.counters["closing_ms"] = 1000 * sum.closing / n;
}
BENCHMARK(BM_PoissonMethod)->Arg(6)->Arg(7)->Arg(8)->Unit(benchmark::kMillisecond)->MinTime(5.0);

// The same clouds (depth → points → ROI crop, done outside the timing), then Open3D alone.
void BM_PlainOpen3dChain(benchmark::State& state) {
  set_surface_threads_for_this_thread(1);
  open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
  const Recording& r = recording();
  std::vector<open3d::geometry::PointCloud> clouds;
  for (size_t k = 0; k < 6; ++k) {
    open3d::geometry::PointCloud pc;
    for (const auto& f : r.sets[k].frames) {
      const PointCloud p =
          depth_to_points(f->depth, r.rig.cameras.at(r.cameras[f->camera].name), r.roi, {}, {0.0});
      pc.points_.insert(pc.points_.end(), p.points.begin(), p.points.end());
    }
    clouds.push_back(std::move(pc));
  }
  size_t k = 0;
  for (auto _ : state) {
    open3d::geometry::PointCloud pc = clouds[k++ % clouds.size()];
    pc.EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(30));
    pc.OrientNormalsConsistentTangentPlane(10);
    auto [mesh, density] = open3d::geometry::TriangleMesh::CreateFromPointCloudPoisson(
        pc, static_cast<size_t>(state.range(0)), 0.0f, 1.1f, false, 1);
    benchmark::DoNotOptimize(mesh->vertices_.size());
  }
}
BENCHMARK(BM_PlainOpen3dChain)->Arg(6)->Arg(7)->Arg(8)->Unit(benchmark::kMillisecond)->MinTime(5.0);

}  // namespace
}  // namespace breathcam
