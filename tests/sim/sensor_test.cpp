#include "sim/sensor.h"

#include "io/sensor_noise.h"

#include <cmath>
#include <cstdio>

#include "sim/camera.h"
#include "sim/mesh.h"
#include "sim/rasterize.h"
#include "sim/rng.h"
#include "test_util.h"

namespace breathcam::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A camera `distance` from the origin of the plane z = 0, tilted so that the
// ray through the principal point meets the plane at `incidence_deg`.
SimCamera plane_camera(double distance, double incidence_deg) {
  SimCamera c;
  c.intrinsics = nominal_intrinsics(SensorKind::KinectV2);
  const double el = (90 - incidence_deg) * kPi / 180;
  const Eigen::Vector3d eye(distance * std::cos(el), 0.0, distance * std::sin(el));
  c.world_to_camera = look_at(eye, Eigen::Vector3d::Zero());
  return c;
}

// Exact depth of the plane z = 0 at pixel (u, v): intersect the pixel ray.
double plane_depth(const SimCamera& c, int u, int v) {
  const Eigen::Isometry3d cw = c.world_to_camera.inverse();
  const Eigen::Vector3d d =
      cw.linear() * Eigen::Vector3d((u - c.intrinsics.cx) / c.intrinsics.fx,
                                    (v - c.intrinsics.cy) / c.intrinsics.fy, 1.0);
  return -cw.translation().z() / d.z();  // camera-frame z of the hit, since the ray has z = 1
}

// Exact depth of a large plane z = 0 seen by cam.
DepthRender render_plane(const SimCamera& cam) {
  const TriMesh plane = make_floor(-5, -5, 5, 5, 0.0, 2);
  DepthRender clean;
  clean.reset(cam.intrinsics.width, cam.intrinsics.height);
  rasterize(plane.vertices, plane.faces, 0, cam.world_to_camera, cam.intrinsics, clean);
  clean.finish();
  return clean;
}

struct PlaneStats {
  double mean_err_mm = 0, rms_err_mm = 0, model_rms_mm = 0;
  int valid = 0;
};

// Renders a large plane and compares the sensor's depth with the exact depth
// over the central (2·half)² pixels.
PlaneStats measure_plane(double distance, double incidence_deg, const SensorModel& model,
                         uint64_t seed, int half = 50) {
  const SimCamera cam = plane_camera(distance, incidence_deg);
  const DepthRender clean = render_plane(cam);
  const DepthImage d = apply_sensor(clean, cam.intrinsics, model, {}, seed);
  PlaneStats s;
  double sum = 0, sum2 = 0, model2 = 0;
  const Eigen::Vector3d n_cam = cam.world_to_camera.linear() * Eigen::Vector3d::UnitZ();
  for (int v = 212 - half; v < 212 + half; ++v)
    for (int u = 256 - half; u < 256 + half; ++u) {
      const uint16_t mm = d.at(u, v);
      if (mm == 0) continue;
      const double exact = plane_depth(cam, u, v) * 1000;
      const double e = mm - exact;
      sum += e;
      sum2 += e * e;
      const double th = std::acos(std::abs(n_cam.dot(pixel_ray(cam.intrinsics, u, v))));
      const double sigma = kinect_axial_sigma_mm(exact / 1000, kinect_incidence_term(th));
      model2 += sigma * sigma + 1.0 / 12.0;  // plus 1 mm quantisation
      ++s.valid;
    }
  s.mean_err_mm = sum / s.valid;
  s.rms_err_mm = std::sqrt(sum2 / s.valid);
  s.model_rms_mm = std::sqrt(model2 / s.valid);
  return s;
}

TEST(Sensor, AxialNoiseModelValues) {
  EXPECT_NEAR(kinect_axial_sigma_mm(1.0, kinect_incidence_term(0.0)), 1.3, 1e-12);
  EXPECT_NEAR(kinect_axial_sigma_mm(2.0, kinect_incidence_term(0.0)), 1.7, 1e-12);
  EXPECT_NEAR(kinect_axial_sigma_mm(1.0, kinect_incidence_term(kPi / 4)), 1.3 + 0.1,
              1e-12);  // θ = π/4: θ²/(π/2−θ)² = 1
}

TEST(Sensor, ExactPlaneDepthAtKnownDistanceAndTilt) {
  for (double dist : {1.0, 2.0})
    for (double tilt : {0.0, 30.0, 60.0}) {
      const PlaneStats s = measure_plane(dist, tilt, SensorModel::ideal(), 1);
      std::printf("exact plane %.0f m, %2.0f°: mean error %+.3f mm, rms %.3f mm over %d px\n", dist,
                  tilt, s.mean_err_mm, s.rms_err_mm, s.valid);
      EXPECT_GT(s.valid, 9000);
      EXPECT_LT(std::abs(s.mean_err_mm), 0.2) << dist << " m, " << tilt << "°";
      EXPECT_LT(s.rms_err_mm, 0.35) << dist << " m, " << tilt << "°";  // rounding alone: 0.29
    }
}

TEST(Sensor, NoisyPlaneMeanErrorAndSigmaMatchModel) {
  SensorModel m = SensorModel::ideal();
  m.axial_noise = true;
  for (double dist : {1.0, 2.0})
    for (double tilt : {0.0, 45.0}) {
      const PlaneStats s = measure_plane(dist, tilt, m, 42);
      std::printf(
          "noisy plane %.0f m, %2.0f°: mean error %+.3f mm, rms %.3f mm, model %.3f mm (ratio "
          "%.3f)\n",
          dist, tilt, s.mean_err_mm, s.rms_err_mm, s.model_rms_mm, s.rms_err_mm / s.model_rms_mm);
      EXPECT_LT(std::abs(s.mean_err_mm), 0.2) << dist << " m, " << tilt << "°";
      EXPECT_NEAR(s.rms_err_mm / s.model_rms_mm, 1.0, 0.10) << dist << " m, " << tilt << "°";
    }
}

TEST(Sensor, RangeAndGrazingLimits) {
  const SensorModel m = SensorModel::ideal();
  EXPECT_EQ(measure_plane(0.45, 0, m, 1).valid, 0);     // nearer than 0.5 m
  EXPECT_EQ(measure_plane(1.0, 83, m, 1, 5).valid, 0);  // beyond 80° incidence
  EXPECT_EQ(measure_plane(1.0, 77, m, 1, 5).valid, 100);
}

TEST(Sensor, CommonShiftMovesWholeImage) {
  const SimCamera cam = plane_camera(1.0, 0);
  const DepthRender clean = render_plane(cam);
  const DepthImage a = apply_sensor(clean, cam.intrinsics, SensorModel::ideal(), {}, 1);
  const DepthImage b = apply_sensor(clean, cam.intrinsics, SensorModel::ideal(), {3.0, 0.0}, 1);
  const size_t centre = 212 * 512 + 256;
  EXPECT_EQ(b.mm[centre] - a.mm[centre], 3);
  const DepthImage c = apply_sensor(clean, cam.intrinsics, SensorModel::ideal(), {0.0, 4.0}, 1);
  EXPECT_EQ(c.mm[centre], a.mm[centre]);     // radial shift is zero at the centre…
  EXPECT_NEAR(c.mm[0] - a.mm[0], 4.0, 1.0);  // …and full at the corners
}

TEST(Sensor, FlyingPixelsAppearBetweenForegroundAndBackground) {
  const SimCamera cam = plane_camera(1.2, 0);
  TriMesh scene = make_floor(-5, -5, 5, 5, 0.0, 2);
  append(scene, make_box({-0.1, -0.1, 0.0}, {0.1, 0.1, 0.3}));
  DepthRender clean;
  clean.reset(cam.intrinsics.width, cam.intrinsics.height);
  rasterize(scene.vertices, scene.faces, 0, cam.world_to_camera, cam.intrinsics, clean);
  clean.finish();
  SensorModel m = SensorModel::ideal();
  m.flying_pixel_prob = 1.0;
  const DepthImage d = apply_sensor(clean, cam.intrinsics, m, {}, 5);
  int between = 0;
  for (uint16_t z : d.mm) between += z > 930 && z < 1170;  // box top 900 mm, floor 1200 mm
  EXPECT_GT(between, 100);
  const DepthImage ideal = apply_sensor(clean, cam.intrinsics, SensorModel::ideal(), {}, 5);
  int ideal_between = 0;
  for (uint16_t z : ideal.mm) ideal_between += z > 930 && z < 1170;
  EXPECT_EQ(ideal_between, 0);
}

TEST(Sensor, SameSeedSameImage) {
  const SimCamera cam = plane_camera(1.0, 20);
  const DepthRender clean = render_plane(cam);
  const SensorModel m;
  EXPECT_EQ(apply_sensor(clean, cam.intrinsics, m, {}, 9).mm,
            apply_sensor(clean, cam.intrinsics, m, {}, 9).mm);
  EXPECT_NE(apply_sensor(clean, cam.intrinsics, m, {}, 9).mm,
            apply_sensor(clean, cam.intrinsics, m, {}, 10).mm);
}

}  // namespace
}  // namespace breathcam::sim

namespace breathcam::sim {
namespace {

TEST(FastRng, NormalHasUnitVarianceAndZeroMean) {
  FastRng rng(11);
  double s = 0, s2 = 0;
  const int n = 2000000;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal();
    s += x;
    s2 += x * x;
  }
  EXPECT_NEAR(s / n, 0.0, 0.003);
  EXPECT_NEAR(s2 / n, 1.0, 0.005);
}

}  // namespace
}  // namespace breathcam::sim
