#include "breath/tidal_flow.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "breath/detail/format.h"
#include "breath/detail/mean_sd.h"
#include "io/detail/median.h"

namespace breathcam {

namespace {

using detail::fmt;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMaxInflation = 1000;

[[noreturn]] void fail(const char* who, const std::string& what) {
  throw std::invalid_argument(std::string(who) + ": " + what);
}

void check_curve(const char* who, const std::vector<VolumeSample>& c) {
  for (size_t i = 0; i < c.size(); ++i) {
    if (!std::isfinite(c[i].t_s) || !std::isfinite(c[i].volume_ml))
      fail(who, fmt("sample %g is not finite", i));
    if (i > 0 && !(c[i].t_s > c[i - 1].t_s))
      fail(who, fmt("sample %g (t = %g s) is not after the one before it", i, c[i].t_s));
  }
}

void check_options(const char* who, const TidalFlowOptions& o) {
  if (!(o.smoothing_cycles > 0 && o.min_half_window_samples >= 0 && o.peak_grid_samples > 0 &&
        o.peak_fit_top >= 0 && o.peak_fit_top < 1))
    fail(who, fmt("options out of range (smoothing_cycles %g, peak_fit_top %g)", o.smoothing_cycles,
                  o.peak_fit_top));
}

double median_interval(const std::vector<VolumeSample>& c) {
  std::vector<double> d;
  for (size_t i = 1; i < c.size(); ++i) d.push_back(c[i].t_s - c[i - 1].t_s);
  return detail::median(d);
}

// Weighted least squares y ≈ a + b·x + c·x²: the moments of its normal equations
// [S0 S1 S2; S1 S2 S3; S2 S3 S4]·(a, b, c) = R, solved by Cramer's rule.
struct Quadratic {
  double S[5] = {0, 0, 0, 0, 0}, R[3] = {0, 0, 0};
  double a = kNaN, b = kNaN, c = kNaN;
  void add(double x, double y, double w) {
    for (int k = 0; k < 5; ++k, w *= x) {
      S[k] += w;
      if (k < 3) R[k] += w * y;
    }
  }
  // max_inflation: the slope's variance ÷ a sample's, × S0, at most this (6.9 for a
  // full tricube window, 272 one-sided at the curve's ends; more: a gap).
  bool solve(double max_inflation = kMaxInflation) {
    const double m00 = S[2] * S[4] - S[3] * S[3], m01 = S[1] * S[4] - S[2] * S[3],
                 m02 = S[1] * S[3] - S[2] * S[2];
    const double det = S[0] * m00 - S[1] * m01 + S[2] * m02;
    if (!(det > 0) || !((S[0] * S[4] - S[2] * S[2]) * S[0] < max_inflation * det)) return false;
    a = (R[0] * m00 - R[1] * m01 + R[2] * m02) / det;
    b = (S[0] * (R[1] * S[4] - S[3] * R[2]) - R[0] * m01 + S[2] * (S[1] * R[2] - R[1] * S[2])) /
        det;
    c = (S[0] * (S[2] * R[2] - R[1] * S[3]) - S[1] * (S[1] * R[2] - R[1] * S[2]) + R[0] * m02) /
        det;
    return true;
  }
};

struct Fit {
  double level = kNaN, slope = kNaN;  // mL, mL/s at t
};

// The local quadratic over the samples within (t − h, t + h), u = (t_i − t)/h, with
// tricube weights: a symmetric kernel, so no phase shift, and weights that fall to 0
// at the window's edge, so that the fit is smooth in t. Needs 4 samples of weight.
Fit local_fit(const std::vector<VolumeSample>& c, double t, double h) {
  auto it = std::lower_bound(c.begin(), c.end(), t - h,
                             [](const VolumeSample& s, double x) { return s.t_s < x; });
  const double v0 = it != c.end() ? it->volume_ml : 0;  // for precision
  Quadratic q;
  int n = 0;
  for (; it != c.end() && it->t_s < t + h; ++it) {
    const double u = (it->t_s - t) / h, a = 1 - std::abs(u * u * u);
    if (a * a * a > 0) q.add(u, it->volume_ml - v0, a * a * a), ++n;
  }
  if (n < 4 || !q.solve()) return {};
  return {v0 + q.a, q.b / h};
}

double half_window(const std::vector<VolumeSample>& c, double period_s, const TidalFlowOptions& o) {
  return std::max(0.5 * o.smoothing_cycles * period_s,
                  o.min_half_window_samples * median_interval(c));
}

struct Peak {
  double t = kNaN, flow = kNaN;
  std::string why;  // empty when found
};

// The extreme flow (sign · flow largest) in [a, b], searched on a grid where the window
// lies within the curve (one-sided fits at its ends are ~6× noisier). The time is the
// vertex of a parabola fitted to the grid's flows within `top` of the largest (a flat
// top's argmax wanders with the noise; the parabola uses all of the top), and the peak
// flow the smoothed flow there (not the grid's largest, which noise biases upwards).
Peak find_peak(const std::vector<VolumeSample>& c, double a, double b, double h, double step,
               double top, double sign) {
  const double lo = std::max(a, c.front().t_s + h), hi = std::min(b, c.back().t_s - h);
  if (!(hi > lo)) return {kNaN, kNaN, "too near the curve's end"};
  const int n = std::max(2, static_cast<int>(std::ceil((hi - lo) / step)));
  auto time = [&](double k) { return lo + (hi - lo) * k / n; };
  std::vector<double> f(n + 1);
  int best = 0;
  for (int k = 0; k <= n; ++k) {
    f[k] = sign * local_fit(c, time(k), h).slope;
    if (!std::isfinite(f[k])) return {kNaN, kNaN, "a gap in the curve"};
    if (f[k] > f[best]) best = k;
  }
  if (best == 0 || best == n || !(f[best] > 0)) return {kNaN, kNaN, "flow peaks at its edge"};
  // The region: first where the grid's flow stays within `top` of its largest, then
  // where the fitted parabola is (a noise dip does not cut it short), until it settles.
  int k0 = best, k1 = best;
  while (k0 > 0 && f[k0 - 1] >= (1 - top) * f[best]) --k0;
  while (k1 < n && f[k1 + 1] >= (1 - top) * f[best]) ++k1;
  k0 = std::min(k0, best - 1), k1 = std::max(k1, best + 1);
  double x = best;
  for (int it = 0; it < 8; ++it) {
    Quadratic q;  // unweighted, in grid steps from the vertex so far
    for (int k = k0; k <= k1; ++k) q.add(k - x, f[k], 1);
    if (!q.solve(std::numeric_limits<double>::infinity()) || !(q.c < 0)) break;
    const double dx = std::clamp(-q.b / (2 * q.c), k0 - x, k1 - x);
    const double fv = q.a + q.b * dx + q.c * dx * dx;
    x += dx;
    if (!(fv > 0) || top <= 0) break;
    const double w = std::sqrt(top * fv / -q.c);  // where the parabola is (1 − top)·fv
    const int j0 = std::max(0, static_cast<int>(std::floor(x - w)));
    const int j1 = std::min(n, static_cast<int>(std::ceil(x + w)));
    if (j0 == k0 && j1 == k1) break;
    k0 = j0, k1 = j1;
  }
  Peak p;
  p.t = time(x);
  p.flow = sign * local_fit(c, p.t, h).slope;
  return p;
}

int samples_in(const std::vector<VolumeSample>& c, double a, double b) {
  auto cmp = [](const VolumeSample& s, double x) { return s.t_s < x; };
  return static_cast<int>(std::lower_bound(c.begin(), c.end(), std::nextafter(b, INFINITY), cmp) -
                          std::lower_bound(c.begin(), c.end(), a, cmp));
}

}  // namespace

std::vector<double> tidal_flow_ml_s(const std::vector<VolumeSample>& curve, double period_s,
                                    const TidalFlowOptions& o) {
  check_curve("tidal_flow_ml_s", curve);
  check_options("tidal_flow_ml_s", o);
  if (!(period_s > 0) || !std::isfinite(period_s))
    fail("tidal_flow_ml_s", fmt("period_s %g is not a positive time", period_s));
  const double h = half_window(curve, period_s, o);
  std::vector<double> flow(curve.size(), kNaN);
  if (!(h > 0)) return flow;
  for (size_t i = 0; i < curve.size(); ++i) flow[i] = local_fit(curve, curve[i].t_s, h).slope;
  return flow;
}

std::vector<BreathFlow> tidal_flow_parameters(const std::vector<VolumeSample>& curve,
                                              const std::vector<BreathEvent>& breaths,
                                              const TidalFlowOptions& o) {
  const char* who = "tidal_flow_parameters";
  check_curve(who, curve);
  check_options(who, o);
  std::vector<double> durations;
  for (size_t i = 0; i < breaths.size(); ++i) {
    const BreathEvent& b = breaths[i];
    if (!(std::isfinite(b.t_start_s) && std::isfinite(b.t_end_s) && b.t_start_s <= b.t_peak_s &&
          b.t_peak_s <= b.t_end_s))
      fail(who, fmt("breath %g is not t_start ≤ t_peak ≤ t_end (t_start %g s)", i, b.t_start_s));
    durations.push_back(b.t_end_s - b.t_start_s);
  }
  const double period = o.period_s > 0 ? o.period_s : typical_breath_period(durations);
  const double dt = median_interval(curve);
  const double h = half_window(curve, period, o), step = o.peak_grid_samples * dt;
  std::vector<BreathFlow> out(breaths.size());
  if (!(h > 0 && step > 0)) {
    for (BreathFlow& f : out) f.note = "too few samples";
    return out;
  }
  for (size_t i = 0; i < breaths.size(); ++i) {
    const BreathEvent& b = breaths[i];
    BreathFlow& f = out[i];
    auto note = [&](const std::string& s) { f.note += (f.note.empty() ? "" : "; ") + s; };
    const int n_in = samples_in(curve, b.t_start_s, b.t_peak_s);
    if (n_in < o.min_phase_samples) {
      note(fmt("inspiration has %g samples (< %g)", n_in, o.min_phase_samples));
    } else {
      const Peak p = find_peak(curve, b.t_start_s, b.t_peak_s, h, step, o.peak_fit_top, +1);
      if (p.why.empty())
        f.ptif_ml_s = p.flow;
      else
        note("inspiration: " + p.why);
    }
    const int n_ex = samples_in(curve, b.t_peak_s, b.t_end_s);
    if (n_ex < o.min_phase_samples) {
      note(fmt("expiration has %g samples (< %g)", n_ex, o.min_phase_samples));
      continue;
    }
    const Peak p = find_peak(curve, b.t_peak_s, b.t_end_s, h, step, o.peak_fit_top, -1);
    if (!p.why.empty()) {
      note("expiration: " + p.why);
      continue;
    }
    f.ptef_ml_s = p.flow;
    f.tptef_te = (p.t - b.t_peak_s) / (b.t_end_s - b.t_peak_s);
    // Volumes from the same smoothed curve, so that its rounding of the peak
    // lowers VPTEF and VE alike.
    const double v_peak = local_fit(curve, b.t_peak_s, h).level;
    const double ve = v_peak - local_fit(curve, b.t_end_s, h).level;
    if (!std::isfinite(ve))
      note("expiration: no smoothed volume at its ends (a gap, or beyond the curve)");
    else if (!(ve > 0))
      note("expiration: no volume expired");
    else
      f.vptef_ve = std::clamp((v_peak - local_fit(curve, p.t, h).level) / ve, 0.0, 1.0);
  }
  return out;
}

std::vector<std::pair<double, double>> flow_volume_loop(const std::vector<VolumeSample>& curve,
                                                        const std::vector<double>& flow,
                                                        const BreathEvent& breath) {
  if (flow.size() != curve.size())
    fail("flow_volume_loop",
         fmt("flow has %g values for %g samples", double(flow.size()), double(curve.size())));
  check_curve("flow_volume_loop", curve);
  std::vector<std::pair<double, double>> loop;
  // The previous finite flow: before the breath, for the flow at t_start.
  double t_prev = kNaN, f_prev = kNaN, volume = 0;
  for (size_t i = 0; i < curve.size() && curve[i].t_s <= breath.t_end_s; ++i) {
    const double t = curve[i].t_s, f = flow[i];
    if (!std::isfinite(f)) continue;
    if (t < breath.t_start_s) {
      t_prev = t, f_prev = f;
      continue;
    }
    if (loop.empty()) {
      // From t_start: the flow there interpolated (or this sample's, before the curve).
      const double f0 = std::isfinite(f_prev)
                            ? f_prev + (f - f_prev) * (breath.t_start_s - t_prev) / (t - t_prev)
                            : f;
      volume = 0.5 * (f0 + f) * (t - breath.t_start_s);
    } else {
      volume += 0.5 * (f_prev + f) * (t - t_prev);
    }
    loop.emplace_back(volume, f);
    t_prev = t, f_prev = f;
  }
  return loop;
}

TidalFlowSummary summarise_tidal_flow(const std::vector<BreathFlow>& flows) {
  std::vector<double> tptef, vptef;
  for (const BreathFlow& f : flows) {
    if (f.tptef_te) tptef.push_back(*f.tptef_te);
    if (f.vptef_ve) vptef.push_back(*f.vptef_ve);
  }
  const detail::MeanSd t = detail::mean_sd(tptef), v = detail::mean_sd(vptef);
  TidalFlowSummary out;
  out.tptef_te = t.mean, out.tptef_te_sd = t.sd;
  out.vptef_ve = v.mean, out.vptef_ve_sd = v.sd;
  out.breaths = static_cast<int>(tptef.size());
  return out;
}

}  // namespace breathcam
