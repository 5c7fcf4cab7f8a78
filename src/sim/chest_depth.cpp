#include "sim/chest_depth.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "io/error.h"
#include "sim/rasterize.h"
#include "sim/rng.h"

namespace breathcam::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;

SceneSpec adult_scene() {
  SceneSpec s;
  s.phantom = PhantomShape::adult();
  s.mattress_size = {2.0, 0.9};
  return s;
}

void check(const ChestDepthOptions& o) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw Error("chest depth: " + what);
  };
  need(o.distance_m > 0.2, "distance_m must exceed 0.2 m");
  need(o.fps > 0 && o.duration_s > 0, "fps and duration_s must be positive");
  need(o.intrinsics.width > 0 && o.intrinsics.height > 0 && o.intrinsics.fx > 0 &&
           o.intrinsics.fy > 0,
       "intrinsics need a positive size and focal length");
  need(o.rr_bpm > 0 && o.vt_ml > 0, "rr_bpm and vt_ml must be positive");
  need(o.it_fraction > 0 && o.it_fraction <= 0.6, "it_fraction must be in (0, 0.6]");
  need(o.tau_fraction > 0, "tau_fraction must be positive");
  need(o.box_along_m > 0 && o.box_across_m > 0, "the chest box needs a positive size");
  need(o.baseline_mm > 0 && o.subpixel_px >= 0 && o.corr_length_px >= 0 && o.common_noise_mm >= 0 &&
           o.drift_sd_mm >= 0 && o.drift_tau_s > 0,
       "noise parameters must not be negative (baseline and drift time positive)");
  need(o.invalid_fraction >= 0 && o.invalid_fraction < 1, "invalid_fraction must be in [0, 1)");
}

BreathingCurve paced_breathing(const ChestDepthOptions& o) {
  check(o);
  const double period = 60.0 / o.rr_bpm;
  SpontaneousSettings s;
  s.rr_bpm = o.rr_bpm;
  s.rr_cv = o.rr_cv;
  s.vt_ml = o.vt_ml;
  s.vt_cv = o.vt_cv;
  s.it_s = o.it_fraction * period;
  s.it_cv = o.it_cv;
  s.tau_s = o.tau_fraction * period;
  return BreathingCurve::spontaneous(s, o.duration_s, mix_seed(o.seed, 0xB8EA7));
}

// Height of the phantom's rest surface at (x, y): z = h·√(1 − ρ^k), ρ the
// superellipse radius (phantom.h); 0 outside the outline.
double rest_height(const PhantomShape& s, double x, double y) {
  const double p = s.footprint_exponent;
  const double rho = std::pow(std::pow(std::abs(x - s.center.x()) / s.half_length_m, p) +
                                  std::pow(std::abs(y - s.center.y()) / s.half_width_m, p),
                              1 / p);
  return rho >= 1 ? 0.0 : s.height_m * std::sqrt(1 - std::pow(rho, s.profile_exponent));
}
}  // namespace

Intrinsics d435_intrinsics() {
  Intrinsics in;
  in.width = 848;
  in.height = 480;
  in.fx = in.fy = 420.0;
  in.cx = 424.0;
  in.cy = 240.0;
  return in;
}

ChestDepthSimulator::ChestDepthSimulator(const ChestDepthOptions& o)
    : o_(o), scene_(adult_scene()), breathing_(paced_breathing(o)) {
  const PhantomShape& ph = scene_.spec().phantom;
  const double xc = ph.center.x() + ph.chest_center * ph.half_length_m + o.box_offset_m;
  const double yc = ph.center.y();
  target_ = {xc, yc, rest_height(ph, xc, yc)};

  // The camera, looking at the box's centre from distance_m.
  camera_.name = "d435";
  camera_.intrinsics = o.intrinsics;
  camera_.intrinsics.distortion.reset();
  camera_.fps = o.fps;
  camera_.phase_s = 0;
  camera_.jitter_s = 0;
  camera_.drop_prob = 0;
  const double el = o.elevation_deg * kPi / 180, az = o.azimuth_deg * kPi / 180;
  const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  camera_.world_to_camera = look_at(target_ + o.distance_m * dir, target_);

  // The image box: the world rectangle's outline, lifted onto the rest surface,
  // projected; the box is every pixel whose centre lies in the bounding
  // rectangle of that projection.
  const Intrinsics& K = camera_.intrinsics;
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  const int n = 40;
  for (int side = 0; side < 4; ++side)
    for (int i = 0; i <= n; ++i) {
      const double s = static_cast<double>(i) / n - 0.5;
      const double ex = side < 2 ? (side == 0 ? -0.5 : 0.5) : s;
      const double ey = side < 2 ? s : (side == 2 ? -0.5 : 0.5);
      const double x = xc + ex * o.box_along_m, y = yc + ey * o.box_across_m;
      const Eigen::Vector3d pc =
          camera_.world_to_camera * Eigen::Vector3d(x, y, rest_height(ph, x, y));
      if (pc.z() <= 0) throw Error("chest depth: the chest box is behind the camera");
      const double u = K.fx * pc.x() / pc.z() + K.cx, v = K.fy * pc.y() / pc.z() + K.cy;
      umin = std::min(umin, u);
      umax = std::max(umax, u);
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    }
  box_.u0 = static_cast<int>(std::ceil(umin));
  box_.u1 = static_cast<int>(std::floor(umax));
  box_.v0 = static_cast<int>(std::ceil(vmin));
  box_.v1 = static_cast<int>(std::floor(vmax));
  if (box_.u0 < 0 || box_.v0 < 0 || box_.u1 >= K.width || box_.v1 >= K.height || box_.width() < 1 ||
      box_.height() < 1)
    throw Error("chest depth: the chest box does not lie inside the image");

  // Only the box is rendered: the same pinhole with the principal point shifted.
  crop_ = camera_;
  crop_.intrinsics.width = box_.width();
  crop_.intrinsics.height = box_.height();
  crop_.intrinsics.cx = K.cx - box_.u0;
  crop_.intrinsics.cy = K.cy - box_.v0;
  {
    DepthRender r;
    scene_.render(scene_.torso()->rest_vertices(), crop_, r);
    for (size_t i = 0; i < r.z.size(); ++i)
      if (r.face[i] < 0 || r.materials[r.face[i]] != kTorso)
        throw Error("chest depth: the chest box sees more than the torso");
  }

  for (int64_t k = 0;; ++k) {
    const double t = k / o.fps;
    if (t >= o.duration_s) break;
    times_.push_back(t);
  }

  // Posture drift: Ornstein–Uhlenbeck over the frames, started stationary.
  drift_mm_.assign(times_.size(), 0.0);
  if (o.noise && o.drift_sd_mm > 0) {
    FastRng rng(mix_seed(o.seed, 0xD21F7));
    const double a = std::exp(-1 / (o.fps * o.drift_tau_s));
    const double b = o.drift_sd_mm * std::sqrt(1 - a * a);
    double x = o.drift_sd_mm * rng.normal();
    for (size_t k = 0; k < times_.size(); ++k) {
      if (k > 0) x = a * x + b * rng.normal();
      drift_mm_[k] = x;
    }
  }

  // The blur of the per-pixel noise: a Gaussian of σ = corr_length / 2 (white
  // noise blurred by σ has correlation exp(−r²/(4σ²))), cut at 3σ.
  const double sb = 0.5 * o.corr_length_px;
  if (sb > 0) {
    const int m = static_cast<int>(std::ceil(3 * sb));
    double sum = 0, sum2 = 0;
    for (int k = -m; k <= m; ++k) {
      const double w = std::exp(-0.5 * k * k / (sb * sb));
      kernel_.push_back(static_cast<float>(w));
      sum += w;
    }
    for (float& w : kernel_) {
      w = static_cast<float>(w / sum);
      sum2 += static_cast<double>(w) * w;
    }
    kernel_gain_ = static_cast<float>(1 / sum2);  // 2-D: Σk² = (Σk1²)²; σ ∝ its root
  } else {
    kernel_ = {1.0f};
    kernel_gain_ = 1;
  }
}

void ChestDepthSimulator::torso_vertices(double t, std::vector<Eigen::Vector3d>& out) const {
  const TorsoPhantom& torso = *scene_.torso();
  const double delta = breathing_.volume_ml(t);
  const Eigen::Vector2d ab = torso.solve(delta, o_.abdomen_fraction * delta);
  torso.vertices_at(ab.x(), ab.y(), out);
}

void ChestDepthSimulator::render_clean_box(double t, std::vector<float>& clean_mm) const {
  thread_local std::vector<Eigen::Vector3d> verts;
  thread_local DepthRender r;
  torso_vertices(t, verts);
  scene_.render(verts, crop_, r);
  clean_mm.resize(r.z.size());
  for (size_t i = 0; i < r.z.size(); ++i) clean_mm[i] = 1000.0f * r.z[i];
}

double ChestDepthSimulator::clean_height_mm(double t) const {
  thread_local std::vector<float> z;
  render_clean_box(t, z);
  double s = 0;
  for (float v : z) s += v;
  return -s / static_cast<double>(z.size());
}

void ChestDepthSimulator::render_frame(int index, BoxFrame& f) const {
  f.t_s = times_.at(index);
  render_clean_box(f.t_s, f.clean_mm);
  f.drift_mm = drift_mm_[index];
  f.depth_mm = f.clean_mm;
  if (!o_.noise) return;

  const int W = box_.width(), H = box_.height();
  const int m = static_cast<int>(kernel_.size() / 2), K = static_cast<int>(kernel_.size());
  const int Wp = W + 2 * m, Hp = H + 2 * m;
  FastRng rng(mix_seed(o_.seed, 0xC4E57, static_cast<uint64_t>(index) + 1));

  // Frame-wide disparity error: an offset and a tilt (px of disparity).
  const Intrinsics& in = camera_.intrinsics;
  const double sd_common = o_.common_noise_mm * in.fx * o_.baseline_mm / 1e6;
  const double c0 = sd_common * rng.normal(), cu = sd_common * rng.normal(),
               cv = sd_common * rng.normal();

  // Per-pixel disparity noise: white, blurred separably, rescaled to unit σ.
  thread_local std::vector<float> white, rows, field;
  white.resize(static_cast<size_t>(Wp) * Hp);
  const float* table = FastRng::normal_table();
  for (size_t i = 0; i < white.size(); i += 4) {
    uint64_t bits = rng.next();
    for (size_t j = i; j < std::min(i + 4, white.size()); ++j, bits >>= 16)
      white[j] = FastRng::normal_from_bits(table, static_cast<uint16_t>(bits));
  }
  rows.assign(static_cast<size_t>(W) * Hp, 0.0f);
  for (int y = 0; y < Hp; ++y) {
    const float* src = &white[static_cast<size_t>(y) * Wp];
    float* dst = &rows[static_cast<size_t>(y) * W];
    for (int k = 0; k < K; ++k) {
      const float w = kernel_[k];
      for (int x = 0; x < W; ++x) dst[x] += w * src[x + k];
    }
  }
  field.assign(static_cast<size_t>(W) * H, 0.0f);
  for (int y = 0; y < H; ++y) {
    float* dst = &field[static_cast<size_t>(y) * W];
    for (int k = 0; k < K; ++k) {
      const float w = kernel_[k];
      const float* src = &rows[static_cast<size_t>(y + k) * W];
      for (int x = 0; x < W; ++x) dst[x] += w * src[x];
    }
  }

  // Depth error = z²·(disparity error) / (fx·baseline), then the drift, the
  // rounding to whole mm and the dropouts.
  const double per_disp = 1 / (in.fx * o_.baseline_mm);  // mm of depth per mm² per px
  const double hu = 0.5 * in.width, hv = 0.5 * in.height;
  FastRng drop(mix_seed(o_.seed, 0xD209, static_cast<uint64_t>(index) + 1));
  for (int y = 0; y < H; ++y) {
    const double vn = (box_.v0 + y - in.cy) / hv;
    for (int x = 0; x < W; ++x) {
      const size_t i = static_cast<size_t>(y) * W + x;
      const double z = f.clean_mm[i];
      const double un = (box_.u0 + x - in.cx) / hu;
      const double disparity = o_.subpixel_px * kernel_gain_ * field[i] + c0 + cu * un + cv * vn;
      double d = z + z * z * per_disp * disparity - f.drift_mm;
      if (o_.quantise) d = std::round(d);
      if (o_.invalid_fraction > 0 && drop.uniform() < o_.invalid_fraction) d = 0;
      f.depth_mm[i] = static_cast<float>(std::max(d, 0.0));
    }
  }
}

ChestDepthCurve ChestDepthSimulator::run() const {
  ChestDepthCurve out;
  out.breaths = breathing_.breaths();
  out.box = box_;
  out.camera = camera_;
  const double zc = 1000 * (camera_.world_to_camera * target_).z();
  out.pixel_noise_mm = zc * zc * o_.subpixel_px / (camera_.intrinsics.fx * o_.baseline_mm);

  BoxFrame f;
  double s_n = 0, s_nn = 0, s_e = 0, s_ee = 0;
  size_t count = 0;
  for (int k = 0; k < frame_count(); ++k) {
    render_frame(k, f);
    double clean = 0, meas = 0;
    size_t valid = 0;
    for (size_t i = 0; i < f.clean_mm.size(); ++i) {
      clean += f.clean_mm[i];
      if (f.depth_mm[i] > 0) {
        meas += f.depth_mm[i];
        ++valid;
      }
    }
    if (valid == 0) continue;
    const double hc = -clean / static_cast<double>(f.clean_mm.size());
    const double hm = -meas / static_cast<double>(valid);
    out.clean.push_back({f.t_s, hc});
    out.curve.push_back({f.t_s, hm});
    const double e = hm - hc, n = e - (o_.noise ? f.drift_mm : 0.0);
    s_e += e;
    s_ee += e * e;
    s_n += n;
    s_nn += n * n;
    ++count;
  }
  if (count > 1) {
    const double c = static_cast<double>(count);
    out.noise_sd_mm = std::sqrt(std::max(0.0, (s_nn - s_n * s_n / c) / (c - 1)));
    out.error_sd_mm = std::sqrt(std::max(0.0, (s_ee - s_e * s_e / c) / (c - 1)));
  }

  if (!out.curve.empty()) {
    const double t0 = out.curve.front().t_s, t1 = out.curve.back().t_s;
    double sum = 0;
    int n = 0;
    for (const Breath& b : out.breaths) {
      if (b.t_start_s < t0 || b.t_peak_s() > t1) continue;
      sum += clean_height_mm(b.t_peak_s()) - clean_height_mm(b.t_start_s);
      ++n;
    }
    out.amplitude_mm = n > 0 ? sum / n : 0;
  }
  return out;
}

double ChestDepthCurve::true_rate_bpm() const {
  return curve.empty() ? 0.0 : sim::true_rate_bpm(breaths, curve.front().t_s, curve.back().t_s);
}

ChestDepthCurve chest_depth_curve(const ChestDepthOptions& options) {
  return ChestDepthSimulator(options).run();
}

}  // namespace breathcam::sim
