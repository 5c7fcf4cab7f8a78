// The D435-like chest-depth curve (sim/chest_depth.h): geometry against an
// independent ray cast of the phantom, the noise against the stereo model it
// claims, determinism, and the per-sample SNR it runs at.
//
// BREATHCAM_WRITE_CHEST_CURVE=PATH writes a curve for people to try
// (`breathcam analyse PATH`), see ChestDepth.WriteCurveWhenAsked.
#include "sim/chest_depth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "io/volume_csv.h"

namespace breathcam::sim {
namespace {

// Mean height (−mean depth, mm) of the box's pixels over a mesh, by casting the
// ray through each pixel centre and intersecting it with every triangle
// (Möller–Trumbore): no rasteriser involved. Returns NaN if a ray misses.
double ray_cast_height(const std::vector<Eigen::Vector3d>& world_vertices,
                       const std::vector<Eigen::Vector3i>& faces, const SimCamera& cam,
                       const ChestBox& box) {
  const Intrinsics& K = cam.intrinsics;
  std::vector<Eigen::Vector3d> V(world_vertices.size());
  for (size_t i = 0; i < V.size(); ++i) V[i] = cam.world_to_camera * world_vertices[i];
  const int W = box.width(), H = box.height();
  std::vector<double> depth(static_cast<size_t>(W) * H, std::numeric_limits<double>::infinity());
  for (const auto& f : faces) {
    const Eigen::Vector3d &a = V[f[0]], &b = V[f[1]], &c = V[f[2]];
    if (a.z() <= 0 || b.z() <= 0 || c.z() <= 0) continue;
    // Pixels whose rays can meet this face: its projected bounding box.
    double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
    for (const Eigen::Vector3d* p : {&a, &b, &c}) {
      const double u = K.fx * p->x() / p->z() + K.cx, v = K.fy * p->y() / p->z() + K.cy;
      umin = std::min(umin, u);
      umax = std::max(umax, u);
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    }
    const int u0 = std::max(box.u0, static_cast<int>(std::floor(umin)));
    const int u1 = std::min(box.u1, static_cast<int>(std::ceil(umax)));
    const int v0 = std::max(box.v0, static_cast<int>(std::floor(vmin)));
    const int v1 = std::min(box.v1, static_cast<int>(std::ceil(vmax)));
    const Eigen::Vector3d e1 = b - a, e2 = c - a;
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        // Ray o + t·d from the camera centre, d.z = 1: t is the depth along the axis.
        const Eigen::Vector3d d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        const Eigen::Vector3d p = d.cross(e2);
        const double det = e1.dot(p);
        if (std::abs(det) < 1e-18) continue;
        const Eigen::Vector3d s = -a;
        const double bu = s.dot(p) / det;
        if (bu < -1e-12 || bu > 1 + 1e-12) continue;
        const Eigen::Vector3d q = s.cross(e1);
        const double bv = d.dot(q) / det;
        if (bv < -1e-12 || bu + bv > 1 + 1e-12) continue;
        const double t = e2.dot(q) / det;
        double& z = depth[static_cast<size_t>(v - box.v0) * W + (u - box.u0)];
        if (t > 0 && t < z) z = t;
      }
  }
  double sum = 0;
  for (double z : depth) {
    if (!std::isfinite(z)) return std::nan("");
    sum += 1000 * z;
  }
  return -sum / static_cast<double>(depth.size());
}

double sd(const std::vector<double>& x) {
  double m = 0, s = 0;
  for (double v : x) m += v;
  m /= x.size();
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / (x.size() - 1));
}

TEST(ChestDepth, BoxLiesOnTheChestAndShrinksWithDistance) {
  for (double d : {1.0, 2.0, 3.0}) {
    ChestDepthOptions o;
    o.distance_m = d;
    const ChestDepthSimulator sim(o);
    const ChestBox& b = sim.box();
    const Intrinsics& K = sim.camera().intrinsics;
    // Straight down: the image's u runs along the body, v across it. The box's
    // top lies nearer than the target (the chest is domed), so a little larger.
    std::printf("%.0f m: box %d × %d px (u %d…%d, v %d…%d)\n", d, b.width(), b.height(), b.u0, b.u1,
                b.v0, b.v1);
    EXPECT_NEAR(b.width(), K.fx * o.box_along_m / d, 0.06 * K.fx * o.box_along_m / d + 1.5);
    EXPECT_NEAR(b.height(), K.fy * o.box_across_m / d, 0.06 * K.fy * o.box_across_m / d + 1.5);
    EXPECT_NEAR(0.5 * (b.u0 + b.u1), K.cx, 1.0);
    EXPECT_NEAR(0.5 * (b.v0 + b.v1), K.cy, 1.0);
    // Its centre is on the chest bump, on the torso's rest surface.
    const PhantomShape& ph = sim.scene().spec().phantom;
    EXPECT_NEAR(sim.target().x(), ph.center.x() + ph.chest_center * ph.half_length_m, 1e-12);
    EXPECT_NEAR(sim.target().z(), ph.height_m, 0.01);
  }
}

TEST(ChestDepth, CleanCurveIsThePhantomsChestHeightByRayCasting) {
  ChestDepthOptions o;
  o.distance_m = 2.0;
  o.duration_s = 30;
  o.noise = false;
  const ChestDepthSimulator sim(o);
  const ChestDepthCurve r = sim.run();
  ASSERT_EQ(r.curve.size(), r.clean.size());
  for (size_t i = 0; i < r.curve.size(); ++i) ASSERT_EQ(r.curve[i].volume_ml, r.clean[i].volume_ml);

  const TorsoPhantom& torso = *sim.scene().torso();
  const BreathingCurve breathing(r.breaths);
  auto height_at_volume = [&](double ml) {
    const Eigen::Vector2d ab = torso.solve(ml, o.abdomen_fraction * ml);
    std::vector<Eigen::Vector3d> v;
    torso.vertices_at(ab.x(), ab.y(), v);
    return ray_cast_height(v, torso.faces(), sim.camera(), sim.box());
  };
  const double rest = height_at_volume(0);
  ASSERT_TRUE(std::isfinite(rest));
  // The camera is distance_m above the box's centre: the mean depth is a little
  // more (the dome falls away from the centre).
  EXPECT_LT(-rest, 1000 * o.distance_m + 20);
  EXPECT_GT(-rest, 1000 * o.distance_m);

  // Samples of the curve against the ray cast at their instant's volume.
  for (size_t i = 0; i < r.clean.size(); i += 37) {
    const double want = height_at_volume(breathing.volume_ml(r.clean[i].t_s));
    EXPECT_NEAR(r.clean[i].volume_ml, want, 2e-3) << "t " << r.clean[i].t_s;
  }

  // The breath amplitude: the box's mean height change from trough to peak.
  double sum = 0, first_order = 0;
  int n = 0;
  for (const Breath& b : r.breaths) {
    if (b.t_start_s < r.curve.front().t_s || b.t_peak_s() > r.curve.back().t_s) continue;
    sum += height_at_volume(b.vt_ml) - rest;  // every breath starts from the baseline
    first_order += b.vt_ml;
    ++n;
  }
  ASSERT_GT(n, 3);
  const double want = sum / n;
  std::printf(
      "breath amplitude of the chest box at 2 m: %.4f mm (ray cast %.4f mm), "
      "%.3f mm per 100 mL of mean Vt %.1f mL\n",
      r.amplitude_mm, want, 100 * want / (first_order / n), first_order / n);
  EXPECT_NEAR(r.amplitude_mm, want, 1e-3 * want);
  // And as the sampled curve shows it, peak-to-trough per breath (15 fps samples
  // miss the exact extremes by little: the half-sine rise is flat at the top).
  for (const Breath& b : r.breaths) {
    if (b.t_start_s < r.curve.front().t_s || b.t_end_s() > r.curve.back().t_s) continue;
    double lo = 1e300, hi = -1e300;
    for (const VolumeSample& s : r.clean)
      if (s.t_s >= b.t_start_s && s.t_s <= b.t_end_s()) {
        lo = std::min(lo, s.volume_ml);
        hi = std::max(hi, s.volume_ml);
      }
    EXPECT_NEAR(hi - lo, height_at_volume(b.vt_ml) - rest, 0.01 * want);
  }
}

// The per-pixel noise: σ = z²·subpixel/(fx·baseline), correlation exp(−r²/ℓ²).
TEST(ChestDepth, PixelNoiseFollowsTheStereoFormula) {
  for (double d : {1.0, 2.0, 3.0}) {
    ChestDepthOptions o;
    o.distance_m = d;
    o.common_noise_mm = 0;
    o.drift_sd_mm = 0;
    o.quantise = false;
    o.invalid_fraction = 0;
    const ChestDepthSimulator sim(o);
    const int W = sim.box().width(), H = sim.box().height();
    std::vector<double> r, centre;
    double c1 = 0, c2 = 0, c4 = 0, var = 0;
    ChestDepthSimulator::BoxFrame f;
    // About 250 000 pixels at every distance: the correlations to ±0.01.
    const int frames = std::min(sim.frame_count(), 250000 / sim.box().pixels() + 1);
    for (int k = 0; k < frames; ++k) {
      sim.render_frame(k, f);
      std::vector<double> n(f.clean_mm.size());
      for (size_t i = 0; i < n.size(); ++i) {
        const double z = f.clean_mm[i];
        // In disparity units: the error ÷ z²/(fx·baseline).
        n[i] = (f.depth_mm[i] - z) * sim.camera().intrinsics.fx * o.baseline_mm / (z * z);
        r.push_back(n[i]);
      }
      centre.push_back(f.depth_mm[(H / 2) * W + W / 2] - f.clean_mm[(H / 2) * W + W / 2]);
      for (int y = 0; y < H; ++y)
        for (int x = 0; x + 4 < W; ++x) {
          const double a = n[y * W + x];
          var += a * a;
          c1 += a * n[y * W + x + 1];
          c2 += a * n[y * W + x + 2];
          c4 += a * n[y * W + x + 4];
        }
    }
    const double s = sd(r);
    const double l = o.corr_length_px;
    std::printf(
        "%.0f m: pixel σ %.3f mm (model %.3f) | disparity σ %.4f px (set %.4f) | "
        "correlation at 1, 2, 4 px: %.3f %.3f %.3f (model %.3f %.3f %.3f)\n",
        d, sd(centre),
        std::pow(1000 * d, 2) * o.subpixel_px / (sim.camera().intrinsics.fx * o.baseline_mm), s,
        o.subpixel_px, c1 / var, c2 / var, c4 / var, std::exp(-1 / (l * l)), std::exp(-4 / (l * l)),
        std::exp(-16 / (l * l)));
    EXPECT_NEAR(s, o.subpixel_px, 0.02 * o.subpixel_px);
    EXPECT_NEAR(c1 / var, std::exp(-1 / (l * l)), 0.03);
    EXPECT_NEAR(c2 / var, std::exp(-4 / (l * l)), 0.03);
    EXPECT_NEAR(c4 / var, std::exp(-16 / (l * l)), 0.03);
  }
}

// The curve's per-sample σ from the model, independently: the box mean of the
// correlated pixel noise (each pixel's σ from its own depth), plus the frame-wide
// offset and tilt, plus the rounding; dropouts (2 %) are left out.
double expected_curve_sd(const ChestDepthSimulator& sim) {
  const ChestDepthOptions& o = sim.options();
  const Intrinsics& K = sim.camera().intrinsics;
  const ChestBox& box = sim.box();
  ChestDepthSimulator::BoxFrame f;
  sim.render_frame(0, f);
  const int W = box.width(), H = box.height();
  const size_t N = f.clean_mm.size();
  std::vector<double> b(N);  // mm of depth per px of disparity
  double mb = 0, mbu = 0, mbv = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = static_cast<size_t>(y) * W + x;
      const double z = f.clean_mm[i];
      b[i] = z * z / (K.fx * o.baseline_mm);
      mb += b[i] / N;
      mbu += b[i] * (box.u0 + x - K.cx) / (0.5 * K.width) / N;
      mbv += b[i] * (box.v0 + y - K.cy) / (0.5 * K.height) / N;
    }
  const double l = o.corr_length_px;
  const int reach = static_cast<int>(std::ceil(4 * l));
  double pix = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int y2 = std::max(0, y - reach); y2 <= std::min(H - 1, y + reach); ++y2)
        for (int x2 = std::max(0, x - reach); x2 <= std::min(W - 1, x + reach); ++x2) {
          const double r2 = (x - x2) * (x - x2) + (y - y2) * (y - y2);
          pix += b[y * W + x] * b[y2 * W + x2] * (l > 0 ? std::exp(-r2 / (l * l)) : r2 == 0);
        }
  pix *= o.subpixel_px * o.subpixel_px / (static_cast<double>(N) * N);
  const double sd_disp = o.common_noise_mm * K.fx * o.baseline_mm / 1e6;
  const double common = sd_disp * sd_disp * (mb * mb + mbu * mbu + mbv * mbv);
  return std::sqrt(pix + common + (o.quantise ? 1.0 / 12 / N : 0));
}

TEST(ChestDepth, CurveNoiseScalesAsDepthSquared) {
  std::printf("distance  box px  pixel σ   curve σ (model)    frame-wide only  amplitude  SNR\n");
  double common1 = 0;
  std::vector<double> sds;
  for (double d : {1.0, 2.0, 3.0}) {
    ChestDepthOptions o;
    o.distance_m = d;
    o.seed = 11;
    const ChestDepthSimulator sim(o);
    const ChestDepthCurve r = sim.run();
    const double want = expected_curve_sd(sim);
    // The frame-wide part alone: a disparity offset, so exactly ∝ z².
    ChestDepthOptions oc = o;
    oc.subpixel_px = 0;
    oc.quantise = false;
    oc.invalid_fraction = 0;
    const ChestDepthCurve rc = chest_depth_curve(oc);
    if (d == 1.0) common1 = rc.noise_sd_mm;
    std::printf("%4.0f m  %7d  %6.2f mm  %6.3f mm (%6.3f)  %6.3f mm       %6.3f mm  %5.2f\n", d,
                r.box.pixels(), r.pixel_noise_mm, r.noise_sd_mm, want, rc.noise_sd_mm,
                r.amplitude_mm, r.snr());
    EXPECT_NEAR(r.noise_sd_mm, want, 0.08 * want);
    // The same seed draws the same frame-wide errors at every distance.
    EXPECT_NEAR(rc.noise_sd_mm, common1 * d * d, 0.03 * common1 * d * d);
    EXPECT_NEAR(
        r.pixel_noise_mm,
        1000.0 * 1000.0 * d * d * o.subpixel_px / (sim.camera().intrinsics.fx * o.baseline_mm),
        1e-9);
    sds.push_back(r.noise_sd_mm);
  }
  // The whole curve's σ grows at least as z² (the pixel part faster: the box
  // has fewer pixels farther away) and not much faster.
  EXPECT_GT(sds[2] / sds[1], 2.25 * 0.95);
  EXPECT_LT(sds[2] / sds[1], 2.25 * 1.25);
  EXPECT_GT(sds[1] / sds[0], 4.0 * 0.95);
}

// At 2–3 m the per-sample noise of the mean is about the breath (SNR ≈ 1).
// With a depth error ∝ z², SNR(2 m) ÷ SNR(3 m) is at least 9/4, so "about 1 at
// both" means ≈ 1.5 at 2 m and ≈ 0.65 at 3 m (geometric mean ≈ 1).
TEST(ChestDepth, SnrIsAboutOneAtTwoToThreeMetres) {
  for (uint64_t seed : {1, 2, 3}) {
    double snr[2];
    for (int k = 0; k < 2; ++k) {
      ChestDepthOptions o;
      o.distance_m = 2.0 + k;
      o.seed = seed;
      const ChestDepthCurve r = chest_depth_curve(o);
      snr[k] = r.snr();
      std::printf("seed %d, %.0f m: amplitude %.3f mm, σ %.3f mm (with drift %.3f), SNR %.2f\n",
                  static_cast<int>(seed), o.distance_m, r.amplitude_mm, r.noise_sd_mm,
                  r.error_sd_mm, r.snr());
      EXPECT_GT(r.snr(), 0.5);
      EXPECT_LT(r.snr(), 1.8);
    }
    const double gm = std::sqrt(snr[0] * snr[1]);
    EXPECT_GT(gm, 0.8) << "seed " << seed;
    EXPECT_LT(gm, 1.25) << "seed " << seed;
    EXPECT_GT(snr[0] / snr[1], 2.25 * 0.95);
  }
}

TEST(ChestDepth, DeterministicPerSeed) {
  ChestDepthOptions o;
  o.duration_s = 20;
  o.seed = 5;
  const ChestDepthCurve a = chest_depth_curve(o), b = chest_depth_curve(o);
  ASSERT_EQ(a.curve.size(), b.curve.size());
  ASSERT_EQ(a.curve.size(), 300u);
  for (size_t i = 0; i < a.curve.size(); ++i) {
    EXPECT_EQ(a.curve[i].t_s, b.curve[i].t_s);
    EXPECT_EQ(a.curve[i].volume_ml, b.curve[i].volume_ml);
  }
  EXPECT_EQ(a.noise_sd_mm, b.noise_sd_mm);
  ASSERT_EQ(a.breaths.size(), b.breaths.size());
  for (size_t i = 0; i < a.breaths.size(); ++i)
    EXPECT_EQ(a.breaths[i].t_start_s, b.breaths[i].t_start_s);
  o.seed = 6;
  const ChestDepthCurve c = chest_depth_curve(o);
  int same = 0;
  for (size_t i = 0; i < a.curve.size(); ++i) same += a.curve[i].volume_ml == c.curve[i].volume_ml;
  EXPECT_LT(same, 10);
  EXPECT_NE(a.breaths.front().t_start_s, c.breaths.front().t_start_s);
}

// BREATHCAM_WRITE_CHEST_CURVE=PATH ./sim_tests --gtest_filter=ChestDepth.WriteCurveWhenAsked
// writes a curve (t_s, volume_ml = height in mm) for `breathcam analyse PATH`;
// BREATHCAM_CHEST_DISTANCE_M, BREATHCAM_CHEST_RR_BPM and BREATHCAM_CHEST_SEED
// change the defaults (2 m, 12 /min, seed 1). Skipped otherwise.
TEST(ChestDepth, WriteCurveWhenAsked) {
  const char* path = std::getenv("BREATHCAM_WRITE_CHEST_CURVE");
  if (!path || !*path) GTEST_SKIP() << "BREATHCAM_WRITE_CHEST_CURVE is not set";
  ChestDepthOptions o;
  if (const char* v = std::getenv("BREATHCAM_CHEST_DISTANCE_M")) o.distance_m = std::stod(v);
  if (const char* v = std::getenv("BREATHCAM_CHEST_RR_BPM")) o.rr_bpm = std::stod(v);
  if (const char* v = std::getenv("BREATHCAM_CHEST_SEED")) o.seed = std::stoull(v);
  const ChestDepthCurve r = chest_depth_curve(o);
  write_volume_csv(path, r.curve);
  const double t0 = r.curve.front().t_s, t1 = r.curve.back().t_s;
  double first = 0, last = 0;
  int n = 0;
  for (const Breath& b : r.breaths)
    if (b.t_start_s >= t0 && b.t_end_s() <= t1) {
      if (n++ == 0) first = b.t_peak_s();
      last = b.t_peak_s();
    }
  std::printf(
      "wrote %s: %zu samples, %.0f m, set %.1f /min (true %.3f /min over %d breaths), "
      "amplitude %.3f mm, σ %.3f mm, SNR %.2f\n",
      path, r.curve.size(), o.distance_m, o.rr_bpm, n > 1 ? 60.0 * (n - 1) / (last - first) : 0.0,
      n, r.amplitude_mm, r.noise_sd_mm, r.snr());
}

}  // namespace
}  // namespace breathcam::sim
