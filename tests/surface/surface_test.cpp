// The surface steps against closed-form shapes: a plane, a hemisphere.
#include <cmath>
#include <random>

#include "surface/depth_to_points.h"
#include "surface/normals.h"
#include "surface/outlier_removal.h"
#include "surface/ply.h"
#include "surface/poisson_reconstruction.h"
#include "test_util.h"

namespace breathcam {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A camera 1 m above the origin looking straight down (world z up).
CameraParameters camera_above() {
  CameraParameters c;
  c.intrinsics = {160, 120, 150.0, 150.0, 79.5, 59.5, std::nullopt};
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // camera z = −world z, camera y = −world y
  c.world_to_camera.linear() = R;
  c.world_to_camera.translation() = -R * Eigen::Vector3d(0, 0, 1.0);
  return c;
}

Roi big_box() {
  Roi r;
  r.min = {-1, -1, -0.5};
  r.max = {1, 1, 0.5};
  return r;
}

TEST(DepthToPoints, PlaneAtKnownHeight) {
  const CameraParameters cam = camera_above();
  DepthImage d{160, 120, std::vector<uint16_t>(160 * 120, 900)};  // 0.9 m: the plane z = 0.1
  const PointCloud pts = depth_to_points(d, cam, big_box());
  ASSERT_EQ(pts.size(), 160u * 120u);
  for (const auto& p : pts.points) EXPECT_NEAR(p.z(), 0.1, 1e-9);
  // Pixel (79.5, 59.5) is the optical axis: the point straight below the camera.
  DepthImage one{160, 120, std::vector<uint16_t>(160 * 120, 0)};
  one.mm[59 * 160 + 79] = 1000;
  const PointCloud p1 = depth_to_points(one, cam, big_box());
  ASSERT_EQ(p1.size(), 1u);
  EXPECT_NEAR(p1.points[0].x(), -0.5 / 150.0, 1e-9);
  EXPECT_NEAR(p1.points[0].y(), 0.5 / 150.0, 1e-9);
}

TEST(DepthToPoints, CropsToTheRoiAndAppliesTheCorrection) {
  const CameraParameters cam = camera_above();
  DepthImage d{160, 120, std::vector<uint16_t>(160 * 120, 1000)};
  Roi roi;
  roi.min = {-0.1, -0.1, -0.01};
  roi.max = {0.1, 0.1, 0.01};
  const PointCloud pts = depth_to_points(d, cam, roi);
  EXPECT_GT(pts.size(), 800u);
  EXPECT_LT(pts.size(), 1000u);  // 0.2 m / (1/150 m a pixel) = 30 pixels a side
  for (const auto& p : pts.points) EXPECT_LE(std::abs(p.x()), 0.1);
  DepthCorrection corr;
  corr.offset_mm = 5;  // the sensor reads 5 mm too far: corrected, the plane is back at z = 0.005
  const PointCloud c = depth_to_points(d, cam, big_box(), corr);
  for (const auto& p : c.points) EXPECT_NEAR(p.z(), 0.005, 1e-9);
}

TEST(DepthToPoints, DropsPixelsAtDepthSteps) {
  const CameraParameters cam = camera_above();
  DepthImage d{160, 120, std::vector<uint16_t>(160 * 120, 1000)};
  for (int v = 0; v < 120; ++v)
    for (int u = 80; u < 160; ++u) d.mm[v * 160 + u] = 900;  // a 10 cm step at u = 80
  DepthToPointsOptions keep;
  keep.max_step_m = 0;
  EXPECT_EQ(depth_to_points(d, cam, big_box(), {}, keep).size(), 160u * 120u);
  const PointCloud cut = depth_to_points(d, cam, big_box());  // default: 2 cm
  EXPECT_EQ(cut.size(), 160u * 120u - 2 * 120u);              // columns 79 and 80 dropped
}

TEST(DepthToPoints, WrongImageSize) {
  DepthImage d{100, 100, std::vector<uint16_t>(100 * 100, 1000)};
  test::expect_error([&] { depth_to_points(d, camera_above(), big_box()); },
                     {"100×100", "160×120"});
}

// Points on the plane z = 0 with seeded noise, plus far outliers.
PointCloud noisy_plane(int n, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::normal_distribution<double> g(0, sigma);
  PointCloud c;
  for (int i = 0; i < n; ++i) c.points.emplace_back(u(rng), u(rng), g(rng));
  return c;
}

TEST(OutlierRemoval, RemovesIsolatedPoints) {
  PointCloud c = noisy_plane(5000, 0.001, 1);
  for (int i = 0; i < 20; ++i) c.points.emplace_back(0.01 * i - 0.1, 0.05, 0.05 + 0.002 * i);
  const PointCloud kept = remove_statistical_outliers(c);
  for (const auto& p : kept.points) EXPECT_LT(std::abs(p.z()), 0.02);
  EXPECT_GT(kept.size(), 4500u);  // the plane itself stays (std_ratio 2)
}

TEST(Normals, OrientedUpOnAPlaneAndAHemisphere) {
  const PointCloud plane = estimate_oriented_normals(noisy_plane(3000, 0.0005, 2));
  ASSERT_EQ(plane.normals.size(), plane.size());
  for (const auto& n : plane.normals) EXPECT_GT(n.z(), 0.95);
  // Hemisphere of radius 0.1: every normal points away from the centre.
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 1);
  PointCloud h;
  while (h.size() < 4000) {
    Eigen::Vector3d d(g(rng), g(rng), g(rng));
    d.normalize();
    if (d.z() > 0.05) h.points.push_back(0.1 * d);
  }
  const PointCloud hn = estimate_oriented_normals(h);
  for (size_t i = 0; i < hn.size(); ++i)
    EXPECT_GT(hn.normals[i].dot(hn.points[i].normalized()), 0.9);
}

TEST(Poisson, HemisphereOnAPlaneHasTheRightShape) {
  // A dome of radius 0.1 on a 0.4 m square of floor: a height field, like a torso on a bed.
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  PointCloud c;
  while (c.size() < 6000) {
    const double x = u(rng), y = u(rng), r2 = x * x + y * y;
    c.points.emplace_back(x, y, r2 < 0.01 ? std::sqrt(0.01 - r2) : 0.0);
  }
  const PointCloud n = estimate_oriented_normals(c);
  PoissonOptions o;
  o.depth = 6;
  const PoissonResult r = poisson_reconstruction(n, o);
  ASSERT_GT(r.mesh.triangles.size(), 1000u);
  EXPECT_GT(r.spacing_m, 0.0005);
  EXPECT_LT(r.spacing_m, 0.01);
  // Trimmed to the data: every vertex within 2 spacings of a point, so none far below the floor.
  for (const auto& v : r.mesh.vertices) {
    EXPECT_GT(v.z(), -0.01);
    EXPECT_LT(v.z(), 0.11);
  }
  EXPECT_LT(r.mesh.vertices.size(), static_cast<size_t>(r.untrimmed_vertices));
}

TEST(Poisson, NeedsNormals) {
  test::expect_error([] { poisson_reconstruction(noisy_plane(100, 0.001, 5)); }, {"no normals"});
}

TEST(Ply, WritesCloudAndMesh) {
  test::TempDir dir;
  const PointCloud c = estimate_oriented_normals(noisy_plane(500, 0.001, 6));
  write_ply(dir / "cloud.ply", c);
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}};
  write_ply(dir / "mesh.ply", m);
  EXPECT_GT(std::filesystem::file_size(dir / "cloud.ply"), 500u * 24);
  EXPECT_GT(std::filesystem::file_size(dir / "mesh.ply"), 3u * 12);
  test::expect_error([&] { write_ply(dir / "no/such/dir/x.ply", m); }, {"x.ply"});
}

}  // namespace
}  // namespace breathcam
