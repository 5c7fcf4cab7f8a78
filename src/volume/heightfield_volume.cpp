#include "volume/heightfield_volume.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <future>
#include <limits>

#include "io/error.h"

namespace breathcam {

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::vector<std::string> camera_names(const std::vector<CameraInfo>& cameras) {
  std::vector<std::string> names;
  for (const CameraInfo& c : cameras) names.push_back(c.name);
  return names;
}

// One camera's grids a (at ta) and b (at tb) around t, interpolated at
// fraction f: cell k's height and weight, false where neither frame saw it.
// Seen in one of the two frames only: that one, at half weight.
bool interpolate_cell(const HeightGrid& a, const HeightGrid& b, double f, size_t k, double& h,
                      double& w) {
  const bool va = a.w[k] > 0, vb = b.w[k] > 0;
  if (!va && !vb) return false;
  if (va && vb) {
    h = (1 - f) * a.h[k] + f * b.h[k];
    w = std::min(a.w[k], b.w[k]);
  } else {
    h = va ? a.h[k] : b.h[k];
    w = 0.5 * (va ? a.w[k] : b.w[k]);
  }
  return true;
}

// One camera's part of a sample: its frames' grids and instants around t.
struct CameraAtT {
  const HeightGrid* a;
  const HeightGrid* b;
  double ta, tb, f;
};

// The sample's time kernel (VolumeSample::taps): each camera contributes its
// two frames' instants, weighted by its share of the sample. A camera's share
// is its share of the fused weight, cell by cell, weighted by the cell's
// height above the mattress (the breath moves the body, not the mattress).
// Empty when every camera has a frame at t.
std::vector<SampleTap> sample_taps(double t, const std::vector<CameraAtT>& used,
                                   const HeightGrid& fused) {
  constexpr double kSame = 1e-6;  // s: a frame at t
  bool interpolated = false;
  for (const CameraAtT& u : used)
    interpolated |= (u.f > 0 && u.f < 1) || std::abs((u.f >= 1 ? u.tb : u.ta) - t) > kSame;
  if (!interpolated) return {};
  std::vector<double> share(used.size(), 0.0);
  double total = 0;
  for (size_t k = 0; k < fused.h.size(); ++k) {
    const float W = fused.w[k], h = fused.h[k];
    if (!(W > 0) || !(h > 0)) continue;
    for (size_t c = 0; c < used.size(); ++c) {
      double hc, wc;
      if (interpolate_cell(*used[c].a, *used[c].b, used[c].f, k, hc, wc)) share[c] += h * wc / W;
    }
    total += h;
  }
  if (!(total > 0)) return {};
  std::vector<SampleTap> taps;
  auto add = [&](double dt, double w) {
    if (!(w > 1e-6)) return;
    for (SampleTap& q : taps)
      if (std::abs(q.dt_s - dt) < kSame) {
        q.weight += static_cast<float>(w);
        return;
      }
    taps.push_back({static_cast<float>(dt), static_cast<float>(w)});
  };
  for (size_t c = 0; c < used.size(); ++c) {
    const double s = share[c] / total;
    add(used[c].ta - t, s * (1 - used[c].f));
    add(used[c].tb - t, s * used[c].f);
  }
  return taps;
}

}  // namespace

double grid_volume_ml(const HeightGrid& g) {
  double sum = 0;
  for (float h : g.h)
    if (!std::isnan(h)) sum += h;
  return sum * g.cell_m * g.cell_m * 1e6;
}

HeightfieldVolume::HeightfieldVolume(std::vector<CameraInfo> cameras, const Rig& rig,
                                     const Roi& roi, HeightfieldOptions options)
    : cameras_(std::move(cameras)),
      roi_(roi),
      o_(options),
      streams_(cameras_.size()),
      clock_(camera_names(cameras_), options.max_gap_s, /*reference_by_phase=*/true,
             options.reference_recheck_s) {
  if (cameras_.empty()) throw Error("heightfield: no cameras");
  if (!(roi.min.array() < roi.max.array()).all()) throw Error("heightfield: the ROI is empty");
  params_ = detail::rig_cameras(cameras_, rig);
  // Each camera's rays and mattress pixels (tens of ms a camera), all at once:
  // a live monitor's first frames wait for them.
  const size_t n = params_.size();
  rays_.resize(n);
  grid_box_.resize(n);
  mattress_px_.resize(n);
  std::vector<std::future<void>> done;
  for (size_t c = 0; c < n; ++c)
    done.push_back(std::async(std::launch::async, [this, c, &roi] {
      rays_[c] = detail::camera_rays(params_[c]);
      grid_box_[c] = project_box(params_[c], roi, 0.01);
      mattress_px_[c] = detail::mattress_pixels(rays_[c], roi, o_.mattress);
    }));
  for (auto& d : done) d.get();
  fused_ = HeightGrid::covering(roi, o_.cell_m);
}

std::vector<VolumeSample> HeightfieldVolume::push(const Frame& f) {
  if (f.camera < 0 || f.camera >= static_cast<int>(streams_.size()))
    throw Error("heightfield: frame of unknown camera " + std::to_string(f.camera));
  if (!o_.mattress_reference) return process(f, {});
  // A given order, or the one chosen for this camera: only that one is fitted.
  MattressReferenceOptions mo = o_.mattress;
  if (mo.field_order < 0 && !field_order_.empty()) mo.field_order = field_order_[f.camera];
  const MattressFit m = detail::fit_mattress_reference(f.depth, mattress_px_[f.camera], mo);
  if (mo.field_order >= 0) return process(f, m.ok ? m.correction : DepthCorrection{});
  held_.push_back({f, m});
  std::vector<int> frames(cameras_.size(), 0);
  for (const Held& h : held_) ++frames[h.frame.camera];
  const int need = std::max(1, o_.field_order_frames);
  if (*std::min_element(frames.begin(), frames.end()) < need &&
      static_cast<int>(held_.size()) < 3 * need * static_cast<int>(cameras_.size()))
    return {};
  return choose_field_orders();
}

std::vector<VolumeSample> HeightfieldVolume::choose_field_orders() {
  std::vector<FieldOrderChooser> choosers(cameras_.size());
  field_order_.assign(cameras_.size(), 0);
  for (const Held& h : held_)
    if (h.fit.ok) field_order_[h.frame.camera] = choosers[h.frame.camera].add(h.fit);
  std::vector<VolumeSample> out;
  for (const Held& h : held_) {
    const DepthCorrection corr =
        h.fit.ok ? h.fit.by_order[field_order_[h.frame.camera]] : DepthCorrection{};
    for (const VolumeSample& v : process(h.frame, corr)) out.push_back(v);
  }
  held_.clear();
  held_.shrink_to_fit();
  return out;
}

std::vector<VolumeSample> HeightfieldVolume::process(const Frame& f, const DepthCorrection& corr) {
  const int reference = clock_.reference();
  const double switched = clock_.switch_t();
  if (!clock_.accept(f.camera, f.t_s)) return {};  // duplicated or out-of-order frame: ignored
  Timed timed{f.t_s, HeightGrid::covering(roi_, o_.cell_m)};
  detail::depth_to_height_grid(f.depth, rays_[f.camera], grid_box_[f.camera], roi_, corr,
                               o_.max_step_m, timed.grid);
  streams_[f.camera].push_back(std::move(timed));
  if (reference < 0 && clock_.reference() >= 0) {
    add_reference_frames();  // just chosen: its frames so far (nothing was dropped before)
  } else {
    if (clock_.switch_t() != switched)  // moved: the new one's frames after the move, if any came
      for (const Timed& g : streams_[clock_.reference()])
        if (g.t > clock_.switch_t()) add_pending(g.t);
    if (clock_.is_reference(f.camera, f.t_s)) add_pending(f.t_s);
  }

  std::vector<VolumeSample> out;
  while (!pending_.empty() && clock_.ready(pending_.front(), o_.hold_s)) {
    out.push_back(compute(pending_.front()));
    pending_.pop_front();
  }
  if (!pending_.empty()) drop_old(pending_.front());
  return out;
}

std::vector<VolumeSample> HeightfieldVolume::finish() {
  std::vector<VolumeSample> out;
  if (!held_.empty()) out = choose_field_orders();
  if (clock_.reference() < 0) {  // a stream too short to choose by the cameras' phases
    clock_.choose_reference();
    if (clock_.reference() >= 0) add_reference_frames();
  }
  for (double t : pending_) out.push_back(compute(t));
  pending_.clear();
  return out;
}

void HeightfieldVolume::add_reference_frames() {
  for (const Timed& g : streams_[clock_.reference()]) pending_.push_back(g.t);
}

void HeightfieldVolume::add_pending(double t) {
  // In time order (a frame may come after a later one of another camera).
  pending_.insert(std::upper_bound(pending_.begin(), pending_.end(), t), t);
}

void HeightfieldVolume::drop_old(double t) {
  // Keep, for each camera, the last frame at or before t and everything after.
  for (Stream& s : streams_)
    while (s.size() >= 2 && s[1].t <= t) s.pop_front();
}

VolumeSample HeightfieldVolume::compute(double t) {
  drop_old(t);
  fused_.clear();
  const size_t cells = fused_.h.size();
  std::vector<double> wsum(cells, 0.0), hsum(cells, 0.0);
  // Each camera's frames around t and its interpolation fraction (for its
  // share of the sample: the taps below).
  std::vector<CameraAtT> used;
  for (size_t c = 0; c < streams_.size(); ++c) {
    const Stream& s = streams_[c];
    if (clock_.stopped(static_cast<int>(c)) || s.empty()) continue;
    // The frames around t (or the nearest one at the ends of the recording).
    const Timed* a = &s.front();
    const Timed* b = a;
    for (size_t k = 0; k + 1 < s.size(); ++k)
      if (s[k].t <= t && s[k + 1].t >= t) {
        a = &s[k];
        b = &s[k + 1];
        break;
      }
    if (t > s.back().t) a = b = &s.back();
    // A frame just before t stands for it alone, whether or not the next has
    // come (so that the sample is the same however the cameras interleave).
    if (a->t <= t && t - a->t <= o_.hold_s) b = a;
    if (std::abs(b->t - a->t) > 2 * o_.max_gap_s) continue;
    const double f = b->t > a->t ? std::clamp((t - a->t) / (b->t - a->t), 0.0, 1.0) : 0.0;
    for (size_t k = 0; k < cells; ++k) {
      double h, w;
      if (!interpolate_cell(a->grid, b->grid, f, k, h, w)) continue;
      hsum[k] += w * h;
      wsum[k] += w;
    }
    used.push_back({&a->grid, &b->grid, a->t, b->t, f});
  }
  size_t seen = 0;
  for (size_t k = 0; k < cells; ++k) {
    fused_.h[k] = wsum[k] > 0 ? static_cast<float>(hsum[k] / wsum[k]) : kNaN;
    fused_.w[k] = static_cast<float>(wsum[k]);
    seen += wsum[k] > 0;
  }
  coverage_ = static_cast<double>(seen) / cells;
  VolumeSample sample{t, 0.0, sample_taps(t, used, fused_)};
  fill_holes(fused_, o_.hole_fill_cells);
  sample.volume_ml = grid_volume_ml(fused_);
  if (observer_) observer_(sample, fused_, coverage_);
  return sample;
}

}  // namespace breathcam
