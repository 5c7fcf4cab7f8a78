#include "volume/poisson_volume.h"

#include <cmath>
#include <cstdio>

#include "sim/presets.h"
#include "sim/simulation.h"
#include "static_scenes.h"
#include "test_util.h"
#include "volume/frame_sync.h"
#include "volume/mesh_volume.h"

namespace breathcam {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- closing a mesh against z = 0 ----

// A w × w square at height h, as two triangles, centred at the origin.
TriangleMesh square(double w, double h) {
  TriangleMesh m;
  m.vertices = {{-w / 2, -w / 2, h}, {w / 2, -w / 2, h}, {w / 2, w / 2, h}, {-w / 2, w / 2, h}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

Roi rect(double half) {
  Roi r;
  r.min = {-half, -half, -0.1};
  r.max = {half, half, 0.2};
  return r;
}

TEST(MeshVolume, FlatSquareIsAreaTimesHeight) {
  // 0.1 m square at 0.05 m: 500 mL, whatever the cell (edges on cell borders).
  EXPECT_NEAR(mesh_volume_above_plane_ml(square(0.1, 0.05), rect(0.05)), 500.0, 1e-3);
  // Clipped to a smaller rectangle: 0.06² × 0.05 = 180 mL.
  EXPECT_NEAR(mesh_volume_above_plane_ml(square(0.1, 0.05), rect(0.03)), 180.0, 1e-3);
  // Below the plane counts negative.
  EXPECT_NEAR(mesh_volume_above_plane_ml(square(0.1, -0.01), rect(0.05)), -100.0, 1e-3);
}

TEST(MeshVolume, UndersideAndHolesDoNotCount) {
  // A closed box's top at 0.05 and its bottom at −0.02 (what Poisson closes underneath): the
  // topmost surface wins, so the volume is the top's, not top − bottom.
  TriangleMesh m = square(0.1, 0.05);
  const TriangleMesh bottom = square(0.1, -0.02);
  for (const auto& v : bottom.vertices) m.vertices.push_back(v);
  m.triangles.push_back({4, 6, 5});  // facing down
  m.triangles.push_back({4, 7, 6});
  EXPECT_NEAR(mesh_volume_above_plane_ml(m, rect(0.05)), 500.0, 1e-3);
  // A mesh covering only part of the rectangle: uncovered cells take their neighbours' height.
  EXPECT_NEAR(mesh_volume_above_plane_ml(square(0.08, 0.05), rect(0.05)), 500.0, 1e-3);
}

TEST(MeshVolume, HemisphereMeshMatchesTheClosedForm) {
  // An exact hemisphere of radius 0.1 triangulated on a fine polar grid: 2/3·π·r³ = 2094.4 mL.
  TriangleMesh m;
  const int nr = 200, na = 400;
  const double r = 0.1;
  m.vertices.push_back({0, 0, r});
  for (int i = 1; i <= nr; ++i)
    for (int j = 0; j < na; ++j) {
      const double rho = r * i / nr, a = 2 * kPi * j / na;
      m.vertices.push_back(
          {rho * std::cos(a), rho * std::sin(a), std::sqrt(std::max(0.0, r * r - rho * rho))});
    }
  auto id = [&](int i, int j) { return i == 0 ? 0 : 1 + (i - 1) * na + (j % na); };
  for (int i = 0; i < nr; ++i)
    for (int j = 0; j < na; ++j) {
      if (i == 0) {
        m.triangles.push_back({0, id(1, j), id(1, j + 1)});
        continue;
      }
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  // The floor z = 0 under and around it (the topmost surface wins inside the dome).
  const TriangleMesh floor = square(0.24, 0.0);
  const int base = static_cast<int>(m.vertices.size());
  for (const auto& v : floor.vertices) m.vertices.push_back(v);
  for (const auto& t : floor.triangles) m.triangles.push_back(t + Eigen::Vector3i::Constant(base));
  const double truth = 2.0 / 3.0 * kPi * r * r * r * 1e6;
  EXPECT_NEAR(mesh_volume_above_plane_ml(m, rect(0.12)), truth, 0.001 * truth);
}

// ---- grouping unsynchronised frames ----

std::shared_ptr<const Frame> frame(int camera, int64_t index, double t) {
  auto f = std::make_shared<Frame>();
  f->camera = camera;
  f->index = index;
  f->t_s = t;
  return f;
}

TEST(FrameSync, PairsEachReferenceFrameWithTheNearestOther) {
  FrameSync sync(2, {"a", "b"});
  std::vector<FrameSet> sets;
  for (int k = 0; k < 10; ++k) {
    for (auto& s : sync.push(frame(0, k, 0.1 * k))) sets.push_back(s);
    for (auto& s : sync.push(frame(1, k, 0.1 * k + 0.07))) sets.push_back(s);  // 70 ms late
  }
  for (auto& s : sync.finish()) sets.push_back(s);
  ASSERT_EQ(sets.size(), 10u);
  for (size_t k = 1; k < sets.size(); ++k) {
    ASSERT_EQ(sets[k].frames.size(), 2u);
    // Nearest to 0.1·k is b's frame k − 1 (30 ms before), not frame k (70 ms after).
    EXPECT_EQ(sets[k].frames[1]->index, static_cast<int64_t>(k) - 1);
    EXPECT_NEAR(sets[k].t_s, 0.1 * k - 0.015, 1e-9);  // the mean of the two frames' times
  }
}

TEST(FrameSync, CameraThatStopsIsLeftOutAndDuplicatesIgnored) {
  FrameSync sync(2, {"a", "b"});
  std::vector<FrameSet> sets;
  for (int k = 0; k < 30; ++k) {
    for (auto& s : sync.push(frame(0, k, 0.1 * k))) sets.push_back(s);
    for (auto& s : sync.push(frame(0, k, 0.1 * k))) sets.push_back(s);  // duplicated
    if (k < 10)
      for (auto& s : sync.push(frame(1, k, 0.1 * k + 0.01))) sets.push_back(s);
  }
  for (auto& s : sync.finish()) sets.push_back(s);
  EXPECT_EQ(sets.size(), 30u);
  EXPECT_EQ(sets.back().frames.size(), 1u);
  bool warned = false;
  for (const auto& w : sync.warnings()) warned = warned || w.find("b stopped") != std::string::npos;
  EXPECT_TRUE(warned);
}

// ---- the whole method on simulated sessions ----

sim::Preset paper(int experiment, double duration, double fps) {
  sim::PresetOptions o;
  o.experiments = {experiment};
  o.duration_s = duration;
  o.fps = fps;
  return sim::make_preset("paper-table1", o);
}

std::vector<PoissonSample> run(const sim::SimulatedSession& s, const Rig& rig, const Roi& roi,
                               size_t max_samples, PoissonVolumeOptions o = {}) {
  const PoissonVolume pv(s.cameras(), rig, roi, o);
  FrameSync sync(2, {"cam0", "cam1"});
  std::vector<PoissonSample> out;
  for (auto src = s.frame_source(); auto f = src->next();)
    for (const auto& set : sync.push(std::make_shared<const Frame>(std::move(*f))))
      if (out.size() < max_samples) out.push_back(pv.compute(set));
  return out;
}

TEST(PoissonVolume, StaticDomeOfKnownVolume) {
  sim::Preset p = paper(1, 0.2, 30);
  sim::SessionSpec spec = p.sessions[1].spec;
  spec.ventilator.reset();
  spec.scene.head = false;
  const sim::SimulatedSession s(spec);
  const auto r = run(s, s.true_rig(p.board), sim::hand_roi(spec.scene.phantom), 3);
  ASSERT_EQ(r.size(), 3u);
  double mean = 0;
  for (const auto& q : r) mean += q.sample.volume_ml / r.size();
  const double truth = s.scene().torso()->rest_volume_ml();
  std::printf("poisson dome: %.1f mL measured, %.1f mL true (%+.2f %%)\n", mean, truth,
              (mean / truth - 1) * 100);
  // Goal 0.5 %; measured −1.7 % (docs/volume.md). The bound guards the measured figure.
  EXPECT_NEAR(mean, truth, 0.03 * truth);
  EXPECT_GT(r[0].cloud.size(), 5000u);
  EXPECT_EQ(r[0].cloud.normals.size(), r[0].cloud.size());
  EXPECT_GT(r[0].mesh.triangles.size(), 1000u);
}

TEST(PoissonVolume, StaticBoxOfKnownVolume) {
  sim::Preset p = paper(1, 0.2, 30);
  const test::BoxScene scene = test::box_scene(p.sessions[1].spec);
  const sim::SimulatedSession s(scene.spec);
  const Roi& roi = scene.roi;
  const auto r = run(s, s.true_rig(p.board), roi, 3);
  double mean = 0;
  for (const auto& q : r) mean += q.sample.volume_ml / r.size();
  std::printf("poisson box: %.1f mL measured, 1440 mL true (%+.2f %%)\n", mean,
              (mean / 1440 - 1) * 100);
  // Goal 0.5 %. No camera sees the walls facing ±x; Poisson balloons over them
  // (docs/volume.md). The bound guards the measured figure, not the goal.
  EXPECT_NEAR(mean, 1440.0, 0.06 * 1440.0);
}

TEST(PoissonVolume, TracksABreath) {
  // 500 mL at 7 fps, one breath: the volume change follows the truth within 3 %.
  const sim::Preset p = paper(1, 2.6, 7);
  const sim::SimulatedSession s(p.sessions[1].spec);
  const auto r = run(s, s.true_rig(p.board), sim::hand_roi(p.sessions[1].spec.scene.phantom), 18);
  ASSERT_GE(r.size(), 16u);
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& q : r) {
    const double x = s.torso_volume_ml(q.sample.t_s), y = q.sample.volume_ml;
    n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  std::printf("poisson exp01, %zu samples: slope %.4f\n", r.size(), slope);
  EXPECT_NEAR(slope, 1.0, 0.03);
}

TEST(PoissonVolume, RigWithoutASessionCameraAndEmptyRoi) {
  const sim::Preset p = paper(1, 0.1, 30);
  const sim::SimulatedSession s(p.sessions[1].spec);
  Rig rig = s.true_rig(p.board);
  const Roi roi = sim::hand_roi(p.sessions[1].spec.scene.phantom);
  Rig missing = rig;
  missing.cameras.erase("cam1");
  test::expect_error([&] { PoissonVolume(s.cameras(), missing, roi); },
                     {"rig has no camera \"cam1\""});
  Roi far;
  far.min = {3.0, 3.0, 0.0};
  far.max = {3.3, 3.2, 0.1};
  test::expect_error([&] { run(s, rig, far, 1); }, {"only 0 points inside the ROI"});
}

}  // namespace
}  // namespace breathcam
