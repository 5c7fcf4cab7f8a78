#include "breath/breath_analysis.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "breath/detail/format.h"
#include "breath/detail/median.h"
#include "io/error.h"

namespace breathcam {

namespace {

using detail::fmt;
using detail::median;

// The curve on a uniform grid at its median sample interval (linear interpolation).
struct Uniform {
  double t0 = 0, dt = 0;
  std::vector<double> v;
  double t(double i) const { return t0 + i * dt; }
};

Uniform resample(const std::vector<VolumeSample>& c) {
  std::vector<double> d;
  for (size_t k = 1; k < c.size(); ++k) d.push_back(c[k].t_s - c[k - 1].t_s);
  Uniform u;
  u.t0 = c.front().t_s;
  u.dt = median(d);
  const size_t n = static_cast<size_t>(std::floor((c.back().t_s - u.t0) / u.dt + 1e-9)) + 1;
  u.v.resize(n);
  size_t k = 0;
  for (size_t i = 0; i < n; ++i) {
    const double t = u.t(static_cast<double>(i));
    while (k + 2 < c.size() && c[k + 1].t_s < t) ++k;
    const double f = std::clamp((t - c[k].t_s) / (c[k + 1].t_s - c[k].t_s), 0.0, 1.0);
    u.v[i] = c[k].volume_ml + f * (c[k + 1].volume_ml - c[k].volume_ml);
  }
  return u;
}

// Centred moving average of 2h + 1 samples, applied twice (a zero-phase triangle).
std::vector<double> smooth(const std::vector<double>& x, int h) {
  auto box = [h](const std::vector<double>& in) {
    const int n = static_cast<int>(in.size());
    std::vector<double> prefix(n + 1, 0.0), out(n);
    for (int i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + in[i];
    for (int i = 0; i < n; ++i) {
      const int a = std::max(0, i - h), b = std::min(n - 1, i + h);
      out[i] = (prefix[b + 1] - prefix[a]) / (b - a + 1);
    }
    return out;
  };
  return box(box(x));
}

// Alternating troughs and peaks of s, each confirmed once s moves `delta` away
// from it (Billauer's peakdet). Starts with a trough.
struct Extremum {
  int i;
  bool peak;
};
std::vector<Extremum> alternating_extrema(const std::vector<double>& s, double delta) {
  std::vector<Extremum> out;
  double mn = std::numeric_limits<double>::infinity(), mx = -mn;
  int mnpos = 0, mxpos = 0;
  bool want_peak = false;  // first a trough
  for (int i = 0; i < static_cast<int>(s.size()); ++i) {
    if (s[i] > mx) mx = s[i], mxpos = i;
    if (s[i] <= mn) mn = s[i], mnpos = i;  // the latest: where a flat baseline ends
    if (want_peak && s[i] < mx - delta) {
      out.push_back({mxpos, true});
      mn = s[i], mnpos = i, want_peak = false;
    } else if (!want_peak && s[i] > mn + delta) {
      out.push_back({mnpos, false});
      mx = s[i], mxpos = i, want_peak = true;
    }
  }
  // The recording may end on the baseline after its last breath: that trough
  // counts once the curve has fallen by delta from the last peak.
  // It is where the curve first reaches that baseline, not the recording's end.
  if (!want_peak && !out.empty() && out.back().peak && s[out.back().i] - mn > delta) {
    while (mnpos > out.back().i && s[mnpos - 1] <= mn + 0.5 * delta) --mnpos;
    out.push_back({mnpos, false});
  }
  return out;
}

// An extremum placed between samples: a local fit of the unsmoothed curve.
struct Refined {
  double t = 0, v = 0;
  bool ok = false;
};

// Least squares over samples [c − w, c + w] of two quadratic arms that meet
// at a knot x0 (scanned in tenths of a sample): v = a + b₁u + c₁u² left of x0,
// a + b₂u + c₂u² right of it (u = x − x0). It fits a corner (the end of a
// ventilator's inspiration, the start of the next) and a rounded extremum
// alike; the fitted curve's extremum in the window gives time and value.
Refined refine(const Uniform& u, int c, int w, bool peak) {
  const int n = static_cast<int>(u.v.size());
  const int a = std::max(0, c - w), b = std::min(n - 1, c + w);
  const int m = b - a + 1;
  const double sign = peak ? 1.0 : -1.0;
  // Without a fit (too few samples, or the extremum at the window's edge): the
  // window's extreme sample, which also moves the next window towards it.
  int ks = c;
  for (int i = a; i <= b; ++i)
    if (sign * (u.v[i] - u.v[ks]) > 0) ks = i;
  Refined best{u.t(ks), u.v[ks]};
  if (m < 7) return best;
  double best_sse = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd A(m, 5);
  Eigen::VectorXd y(m);
  for (int k = 0; k < m; ++k) y[k] = u.v[a + k];
  for (double x0 = a - c + 2; x0 <= b - c - 2 + 1e-9; x0 += 0.1) {
    for (int k = 0; k < m; ++k) {
      const double x = a + k - c - x0;
      const double l = std::min(0.0, x), r = std::max(0.0, x);
      A.row(k) << 1, l, l * l, r, r * r;
    }
    const Eigen::Matrix<double, 5, 1> p = A.colPivHouseholderQr().solve(y);
    const double sse = (A * p - y).squaredNorm();
    if (!(sse < best_sse)) continue;
    // The fitted curve's extremum: the knot, or an arm's vertex inside its side.
    auto f = [&](double x) {
      return x < 0 ? p[0] + p[1] * x + p[2] * x * x : p[0] + p[3] * x + p[4] * x * x;
    };
    // A corner (rising into the knot and falling after it, for a peak) is the
    // extremum: the start of inspiration after a flat expiratory tail, the end of
    // a constant-flow inspiration. Otherwise an arm's vertex.
    double bx = 0, bv = p[0];
    const double lo = a - c - x0, hi = b - c - x0;
    if (!(sign * p[1] >= 0 && sign * p[3] <= 0)) {
      auto consider = [&](double x) {
        if (x >= lo && x <= hi && sign * (f(x) - bv) > 0) bx = x, bv = f(x);
      };
      if (p[2] != 0) consider(std::min(0.0, -p[1] / (2 * p[2])));
      if (p[4] != 0) consider(std::max(0.0, -p[3] / (2 * p[4])));
    }
    // An extremum on the window's edge means the window missed it: not this knot.
    if (bx <= lo + 0.5 || bx >= hi - 0.5) continue;
    best_sse = sse;
    best = {u.t(c + x0 + bx), bv};
  }
  return best;
}

// An extremum fitted on one fixed window of the raw curve, [l, r]. The model
// is refine()'s two quadratic arms, the knot scanned over the window. Fixed
// data for every knot keeps the sums of squares comparable, and the fitted
// value averages the window instead of picking its most extreme noise (which
// biases Vt up and, on a flat expiratory tail, moves the trough early).
// The knot is the extremum: where the rise begins (a trough) or ends (a
// peak). Where the curve still moves towards the extremum past the knot (a
// rounded extremum), an arm's vertex is.
// The fit runs on the recorded samples in [ta, tb], not on the uniform grid:
// interpolating between jittered timestamps would cut the corners it measures.
Refined refine_window(const std::vector<VolumeSample>& curve, double ta, double tb, double dt,
                      bool peak) {
  const auto first = std::lower_bound(curve.begin(), curve.end(), ta,
                                      [](const VolumeSample& a, double t) { return a.t_s < t; });
  std::vector<double> xs, ys;
  for (auto it = first; it != curve.end() && it->t_s <= tb; ++it)
    xs.push_back((it->t_s - ta) / dt), ys.push_back(it->volume_ml);
  const int m = static_cast<int>(xs.size());
  if (m < 8) return {};
  const double sign = peak ? 1.0 : -1.0;
  Eigen::MatrixXd A(m, 5);
  const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(ys.data(), m);
  Eigen::Matrix<double, 5, 1> p;
  auto fit = [&](double x0) {
    for (int k = 0; k < m; ++k) {
      const double x = xs[k] - x0;
      const double a = std::min(0.0, x), b = std::max(0.0, x);
      A.row(k) << 1, a, a * a, b, b * b;
    }
    p = A.colPivHouseholderQr().solve(y);
    return (A * p - y).squaredNorm();
  };
  double best_x = -1, best_sse = std::numeric_limits<double>::infinity();
  auto scan = [&](double from, double to, double step) {
    for (double x0 = from; x0 <= to + 1e-9; x0 += step) {
      const double sse = fit(x0);
      if (sse < best_sse) best_sse = sse, best_x = x0;
    }
  };
  // Knots between the third sample from each end, so each arm has three.
  const double lo = xs[2], hi = xs[m - 3];
  scan(lo, hi, 1);
  if (best_x < 0) return {};
  scan(std::max(lo, best_x - 1), std::min(hi, best_x + 1), 0.1);
  fit(best_x);
  double x = best_x, v = p[0];
  // An arm's vertex (slope b, curvature c at the knot) inside (from, to) of the knot.
  auto vertex = [&](double b, double c, double from, double to) {
    const double xv = -b / (2 * c);
    if (xv > from && xv < to) x = best_x + xv, v = p[0] + b * xv + c * xv * xv;
  };
  if (sign * p[3] > 0 && sign * p[4] < 0)
    vertex(p[3], p[4], 0, xs[m - 1] - best_x);
  else if (peak && !(p[1] > 0) && p[2] < 0)
    vertex(p[1], p[2], -best_x, 0);
  return {ta + x * dt, v, true};
}

// SD by the paper's equations 5, 8, 10: population SD (divided by N).
double population_sd(const std::vector<double>& x, double mean) {
  double s = 0;
  for (double v : x) s += (v - mean) * (v - mean);
  return std::sqrt(s / x.size());
}

}  // namespace

double typical_breath_period(std::vector<double> periods) {
  if (periods.empty()) return 0;
  std::sort(periods.begin(), periods.end());
  const double q1 = periods[periods.size() / 4];
  while (periods.size() > 1 && periods.back() > 2.5 * q1) periods.pop_back();
  return median(periods);
}

BreathSummary analyse_breaths(const std::vector<VolumeSample>& curve, const BreathOptions& o) {
  BreathSummary r;
  if (curve.size() < 8) {
    r.warnings.push_back("too few volume samples (" + std::to_string(curve.size()) +
                         ") to find breaths");
    return r;
  }
  for (size_t k = 1; k < curve.size(); ++k)
    if (!(curve[k].t_s > curve[k - 1].t_s))
      throw Error("breath analysis: volume samples out of time order at t = " +
                  std::to_string(curve[k].t_s) + " s");
  const Uniform u = resample(curve);
  const int hs = std::max(1, static_cast<int>(std::lround(0.5 * o.smooth_s / u.dt)));
  const std::vector<double> s = smooth(u.v, hs);

  // Noise: a robust σ on the recorded samples, each one against the line
  // through its neighbours (zero on straight stretches, so breaths barely enter
  // it). For white noise the residual's variance is σ²(1 + a² + b²).
  std::vector<double> d2;
  for (size_t i = 1; i + 1 < curve.size(); ++i) {
    const double span = curve[i + 1].t_s - curve[i - 1].t_s;
    const double a = (curve[i + 1].t_s - curve[i].t_s) / span, b = 1 - a;
    const double e = curve[i].volume_ml - a * curve[i - 1].volume_ml - b * curve[i + 1].volume_ml;
    d2.push_back(std::abs(e) / std::sqrt(1 + a * a + b * b));
  }
  r.noise_ml = median(d2) / 0.6745;
  // … and σ after the detection smoothing: σ times the kernel's L2 norm.
  std::vector<double> delta(4 * hs + 1, 0.0);
  delta[2 * hs] = 1;
  const std::vector<double> kernel = smooth(delta, hs);
  double w2 = 0;
  for (double w : kernel) w2 += w * w;
  const double smoothed_sigma = r.noise_ml * std::sqrt(w2);

  // Detection: a first pass against the noise, a second against the breaths' own size.
  const double delta1 = std::max(o.min_prominence_sigma * smoothed_sigma, 1e-9);
  auto prominences = [&](const std::vector<Extremum>& e) {
    std::vector<double> p;
    for (size_t k = 1; k + 1 < e.size(); ++k)
      if (e[k].peak) p.push_back(std::min(s[e[k].i] - s[e[k - 1].i], s[e[k].i] - s[e[k + 1].i]));
    return p;
  };
  std::vector<Extremum> ext = alternating_extrema(s, delta1);
  // The typical breath: the median over extrema clearly above the noise (twice
  // the first threshold), so a long pause's noise bumps cannot set it.
  std::vector<double> prom = prominences(ext), clear;
  for (double p : prom)
    if (p >= 2 * delta1) clear.push_back(p);
  const double typical = median(clear.empty() ? prom : clear);
  const double delta2 = std::max(delta1, o.min_prominence_fraction * typical);
  if (delta2 > delta1) ext = alternating_extrema(s, delta2);

  // A last trough on a curve still falling at the recording's end is not the
  // end of that breath: the expiration goes on past the last sample.
  if (ext.size() >= 2 && !ext.back().peak) {
    const int n_s = static_cast<int>(s.size()), c = ext.back().i, p = ext[ext.size() - 2].i;
    const int L = std::max(5, 4 * hs);
    const double still = std::max(0.05 * (s[p] - s[c]), 3 * smoothed_sigma);
    if (n_s - 1 - c < L || s[n_s - 1 - L] - s[n_s - 1] > still) ext.pop_back();
  }

  // Refinement window: a share of the median period, at least 2 samples.
  std::vector<double> periods;
  for (size_t k = 2; k < ext.size(); ++k)
    if (ext[k].peak && ext[k - 2].peak) periods.push_back((ext[k].i - ext[k - 2].i) * u.dt);
  const double period = typical_breath_period(periods);
  const int w =
      std::max(3, static_cast<int>(std::lround(o.fit_half_window_cycles * period / u.dt)));

  std::vector<Refined> at(ext.size());
  for (size_t k = 0; k < ext.size(); ++k) {
    // The smoothed extremum sits off the raw one on an asymmetric breath (towards
    // the slower side): recentre on the fitted extremum until it stays put.
    int c = ext[k].i;
    for (int i = std::max(0, ext[k].i - 2 * hs);
         i <= std::min(static_cast<int>(u.v.size()) - 1, ext[k].i + 2 * hs); ++i)
      if ((ext[k].peak ? 1 : -1) * (u.v[i] - u.v[c]) > 0) c = i;
    Refined f = refine(u, c, w, ext[k].peak);
    for (int iter = 0; iter < 6; ++iter) {
      const int c2 = static_cast<int>(std::lround((f.t - u.t0) / u.dt));
      if (std::abs(c2 - c) <= 1) break;
      c = c2;
      f = refine(u, c, w, ext[k].peak);
    }
    at[k] = f;
  }
  // Each extremum again, on a fixed window between its neighbours, set by
  // levels of the smoothed curve. A trough's window runs from where the
  // previous expiration is 97 % done to the middle of the rise; a peak's from
  // the middle of the rise to where the fall is 30 % done (short, because an
  // expiration falls fastest there and the arms are quadratic).
  const int n_u = static_cast<int>(u.v.size());
  for (size_t k = 0; k < ext.size(); ++k) {
    const int c = ext[k].i;
    const double here = s[c];
    const bool pk = ext[k].peak;
    // Walk from c towards a neighbour until the smoothed curve has moved the
    // given share of the way to that neighbour's level.
    auto walk = [&](int step, double share, int fallback) {
      const size_t nb = step > 0 ? k + 1 : k - 1;
      if (step < 0 ? k == 0 : k + 1 >= ext.size()) return fallback;
      const int j = ext[nb].i;
      const double level = here + share * (s[j] - here);
      int i = c;
      while (i != j && (pk ? s[i + step] > level : s[i + step] < level)) i += step;
      return i + step;
    };
    int l, r;
    if (pk) {
      l = walk(-1, 0.5, std::max(0, c - w));
      r = walk(+1, 0.3, std::min(n_u - 1, c + w));
    } else {
      // The tail's share: 3 %, or 2 σ of the smoothed noise where that is more.
      const double tail =
          k > 0 ? std::max(0.03, 2 * smoothed_sigma / std::max(1e-9, s[ext[k - 1].i] - here))
                : 0.03;
      l = walk(-1, std::min(tail, 0.5), std::max(0, c - static_cast<int>(0.3 * period / u.dt)));
      // The last trough has no rise to stop at: half a period past the point
      // where the curve reached its baseline.
      r = walk(+1, 0.5, std::min(n_u - 1, c + static_cast<int>(0.5 * period / u.dt)));
      l = std::max(l, r - static_cast<int>(period / u.dt));
    }
    // At least three samples a side of the first fit's extremum, so the knot
    // can reach it (the smoothed extremum sits off it, towards the slow side).
    const int ci = static_cast<int>(std::lround((at[k].t - u.t0) / u.dt));
    l = std::clamp(std::min({l, c - 3, ci - 3}), 0, n_u - 1);
    r = std::clamp(std::max({r, c + 3, ci + 3}), 0, n_u - 1);
    const Refined f = refine_window(curve, u.t(l) - 0.5 * u.dt, u.t(r) + 0.5 * u.dt, u.dt, pk);
    if (f.ok) at[k] = f;
  }
  // Extrema within a window of the recording's ends may be cut breaths: not used.
  const double t_first = u.t(w), t_last = u.t(static_cast<double>(u.v.size()) - 1 - w);
  for (size_t k = 1; k + 1 < ext.size(); ++k) {
    if (!ext[k].peak || ext[k - 1].peak || ext[k + 1].peak) continue;
    if (at[k - 1].t < t_first || at[k + 1].t > t_last) continue;
    if (u.t(ext[k - 1].i) < t_first || u.t(ext[k + 1].i) > t_last) continue;
    if (!(at[k - 1].t < at[k].t && at[k].t < at[k + 1].t)) continue;  // a failed refinement
    BreathEvent b;
    b.t_start_s = at[k - 1].t;
    b.t_peak_s = at[k].t;
    b.t_end_s = at[k + 1].t;
    b.insp_ml = at[k].v - at[k - 1].v;
    b.exp_ml = at[k].v - at[k + 1].v;
    b.vt_ml = 0.5 * (b.insp_ml + b.exp_ml);
    b.it_s = b.t_peak_s - b.t_start_s;
    r.breaths.push_back(b);
  }

  if (r.breaths.size() >= 3) {
    std::vector<double> vts;
    for (const auto& b : r.breaths) vts.push_back(b.vt_ml);
    const double limit = o.max_vt_factor * median(vts);
    std::vector<BreathEvent> kept;
    for (const auto& b : r.breaths) {
      if (b.vt_ml <= limit) {
        kept.push_back(b);
        continue;
      }
      r.warnings.push_back(fmt("motion artefact at t = %.1f s not counted as a breath: %.0f mL",
                               b.t_peak_s, b.vt_ml) +
                           fmt(" against a median of %.1f mL", limit / o.max_vt_factor));
    }
    r.breaths = std::move(kept);
  }
  const size_t n = r.breaths.size();
  if (n == 0) {
    r.warnings.push_back("no breath found: the curve is flat or only noise (noise " +
                         fmt("%.2f mL rms)", r.noise_ml));
    return r;
  }
  std::vector<double> vt, it;
  for (const auto& b : r.breaths) vt.push_back(b.vt_ml), it.push_back(b.it_s);
  const double vt_mean = [&] {
    double s2 = 0;
    for (double v : vt) s2 += v;
    return s2 / n;
  }();
  if (vt_mean < o.min_snr * r.noise_ml) {
    r.warnings.push_back(
        fmt("signal too weak: breaths of %.2f mL against %.2f mL rms noise", vt_mean, r.noise_ml));
    r.breaths.clear();
    return r;
  }
  r.vt_ml = vt_mean;
  r.vt_sd_ml = population_sd(vt, vt_mean);
  double it_mean = 0;
  for (double v : it) it_mean += v / n;
  r.it_s = it_mean;
  r.it_sd_s = population_sd(it, it_mean);

  // Eq. 4–6: distances between consecutive peaks.
  if (n < 2) {
    r.warnings.push_back("only one breath: no respiratory rate (it needs two peaks)");
  } else {
    std::vector<double> d;
    for (size_t k = 1; k < n; ++k) d.push_back(r.breaths[k].t_peak_s - r.breaths[k - 1].t_peak_s);
    double D = 0;
    for (double x : d) D += x / d.size();
    const double sd = population_sd(d, D);
    const double md = median(d);
    for (size_t k = 0; k < d.size(); ++k)
      if (d[k] > 2.5 * md)
        r.warnings.push_back(
            fmt("pause: %.1f s between breaths at t = %.1f s", d[k], r.breaths[k].t_peak_s));
    if (sd / D > o.max_period_cv) {
      r.warnings.push_back(
          fmt("breathing too irregular for one rate: breath periods vary by "
              "%.0f %% (limit %.0f %%)",
              100 * sd / D, 100 * o.max_period_cv));
    } else {
      r.rr_bpm = 60 / D;
      r.rr_sd_bpm = 60 * sd / (D * D);
    }
  }
  return r;
}

}  // namespace breathcam
