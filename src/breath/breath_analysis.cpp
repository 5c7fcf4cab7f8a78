#include "breath/breath_analysis.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include "breath/detail/detection.h"
#include "breath/detail/flow_check.h"
#include "breath/detail/format.h"
#include "breath/detail/summary.h"
#include "breath/detail/uniform.h"
#include "breath/sample_noise.h"
#include "io/detail/median.h"
#include "io/error.h"

namespace breathcam {

namespace {

using detail::fmt;
using detail::median;

using detail::Extremum;
using detail::resample;
using detail::Uniform;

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
  const double residual_sd = std::sqrt(fit(best_x) / std::max(1, m - 6));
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
  else if (!peak && p[1] > 0 && p[2] > 0 && p[1] / (2 * p[2]) > 2 &&
           p[1] * p[1] / (4 * p[2]) > 2 * residual_sd)
    // A rounded trough whose knot fell in the rise (on a smooth, sinusoidal
    // breath any knot there fits): the left arm bottoms out over two samples
    // before the knot, deeper than the noise, so the rise began at its
    // vertex. (On a flat expiratory tail such a dip is the noise's, and the
    // knot stays.)
    vertex(p[1], p[2], -best_x, 0);
  return {ta + x * dt, v, true};
}

// A breath from its three times and two volumes; the rest follows (paper's Vt:
// the mean of inspired and expired volume).
BreathEvent breath_event(double t_start, double t_peak, double t_end, double insp, double exp) {
  BreathEvent b;
  b.t_start_s = t_start;
  b.t_peak_s = t_peak;
  b.t_end_s = t_end;
  b.insp_ml = insp;
  b.exp_ml = exp;
  b.vt_ml = 0.5 * (insp + exp);
  b.it_s = t_peak - t_start;
  b.te_s = t_end - t_peak;
  return b;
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

  // The typical rate first: it sets how much detection smooths. It measures
  // the noise too (sample_noise_sigma's σ, and its correlation).
  r.spectral = estimate_rate(curve, o.rate);
  r.noise_ml = r.spectral.noise.sigma;
  // The noise as the spectrum measured it (correlated where the residuals
  // show it); its σ is r.noise_ml.
  const detail::Detection det = detail::detect_extrema(u, r.spectral.noise, r.spectral, o);
  // The fit windows follow a lightly smoothed copy (smooth_s), whatever the
  // detection smoothed, so that heavy detection smoothing (low SNR) or its
  // band-pass does not shape them.
  const int hs = std::max(1, static_cast<int>(std::lround(0.5 * o.smooth_s / u.dt)));
  const bool same = hs == det.h && !det.band_pass;
  const std::vector<double> s = same ? det.s : detail::smooth(u.v, hs);
  const double smoothed_sigma = r.noise_ml * detail::kernel_norm(hs);
  std::vector<Extremum> ext = det.extrema;
  // Each moves to that copy's own extremum within the detection smoothing's
  // reach (and halfway to its neighbours at most).
  for (size_t k = 0; k < ext.size() && !same; ++k) {
    const auto& e = det.extrema;
    const int lo = std::max(k > 0 ? (e[k - 1].i + e[k].i + 1) / 2 : 0, e[k].i - det.h);
    const int hi =
        std::min(k + 1 < e.size() ? (e[k].i + e[k + 1].i) / 2 : static_cast<int>(s.size()) - 1,
                 e[k].i + det.h);
    int best = e[k].i;
    for (int i = lo; i <= hi; ++i)
      if ((e[k].peak ? 1 : -1) * (s[i] - s[best]) > 0) best = i;
    ext[k].i = best;
  }
  // A last trough on a curve still falling at the recording's end is not the
  // end of that breath: the expiration goes on past the last sample. Unless
  // the next breath has begun after it (the curve rose by half the breath
  // since): then it ended there, though the next peak, too near the end to
  // be confirmed, is no extremum.
  bool rise_after_last_trough = false;
  if (ext.size() >= 2 && !ext.back().peak) {
    const int n_s = static_cast<int>(s.size()), c = ext.back().i, p = ext[ext.size() - 2].i;
    const int L = std::max(5, 4 * hs);
    const double still = std::max(0.05 * (s[p] - s[c]), 3 * smoothed_sigma);
    const double rise = *std::max_element(s.begin() + c, s.end()) - s[c];
    rise_after_last_trough = rise > std::max(0.5 * (s[p] - s[c]), still);
    if (!rise_after_last_trough && (n_s - 1 - c < L || s[n_s - 1 - L] - s[n_s - 1] > still))
      ext.pop_back();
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
    // It stays strictly between its neighbours (on a rounded trough the fit
    // can otherwise walk up the next rise and past its peak).
    const int lo = k > 0 ? ext[k - 1].i + 1 : 0;
    const int hi = k + 1 < ext.size() ? ext[k + 1].i - 1 : static_cast<int>(u.v.size()) - 1;
    Refined f = refine(u, c, w, ext[k].peak);
    for (int iter = 0; iter < 6; ++iter) {
      const int c2 = static_cast<int>(std::lround((f.t - u.t0) / u.dt));
      if (std::abs(c2 - c) <= 1 || c2 < lo || c2 > hi) break;
      c = c2;
      f = refine(u, c, w, ext[k].peak);
    }
    at[k] = f;
    if (f.t < u.t(lo) || f.t > u.t(hi)) at[k] = {u.t(c), u.v[c], false};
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
      if (step < 0 ? k == 0 : k + 1 >= ext.size()) {
        // The last trough before an unconfirmed rise: towards the level of
        // the peak before it, as far as the curve goes.
        if (!(step > 0 && !pk && rise_after_last_trough && k > 0)) return fallback;
        const double level = here + share * (s[ext[k - 1].i] - here);
        int i = c;
        while (i + 1 < n_u && s[i + 1] < level) ++i;
        return std::min(i + 1, n_u - 1);
      }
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
  // A refinement that lands out of order (past a neighbour's refined time)
  // failed: that extremum keeps its light copy's sample, so that the breath
  // is still counted.
  for (size_t k = 0; k < ext.size(); ++k) {
    const bool after_prev = k == 0 || at[k].t > at[k - 1].t;
    const bool before_next = k + 1 == ext.size() || at[k].t < u.t(ext[k + 1].i);
    if (!(after_prev && before_next)) at[k] = {u.t(ext[k].i), u.v[ext[k].i], false};
  }
  // Extrema within a window of the recording's ends may be cut breaths: not used.
  const double t_first = u.t(w), t_last = u.t(static_cast<double>(u.v.size()) - 1 - w);
  std::vector<double> swing;         // each breath's rise or fall on the smoothed curve, the lesser
  std::vector<BreathGuess> guesses;  // each breath's extrema, for the whole-breath fit
  for (size_t k = 1; k + 1 < ext.size(); ++k) {
    if (!ext[k].peak || ext[k - 1].peak || ext[k + 1].peak) continue;
    if (at[k - 1].t < t_first || at[k + 1].t > t_last) continue;
    if (u.t(ext[k - 1].i) < t_first || u.t(ext[k + 1].i) > t_last) continue;
    if (!(at[k - 1].t < at[k].t && at[k].t < at[k + 1].t)) continue;  // a failed refinement
    const BreathEvent b = breath_event(at[k - 1].t, at[k].t, at[k + 1].t, at[k].v - at[k - 1].v,
                                       at[k].v - at[k + 1].v);
    r.breaths.push_back(b);
    guesses.push_back({b.t_start_s, b.t_peak_s, b.t_end_s, at[k - 1].v, at[k].v, at[k + 1].v});
    const std::vector<double>& sd = det.s;  // how clearly the detection saw it
    const auto& e = det.extrema;
    swing.push_back(std::min(sd[e[k].i] - sd[e[k - 1].i], sd[e[k].i] - sd[e[k + 1].i]));
  }

  // Breaths left out (a movement, a motion artefact) leave their detection
  // swing and their fit's guess with them; `drop(k)` says which. Returns how
  // many went.
  auto drop_breaths = [&](const std::function<bool(size_t)>& drop) {
    std::vector<BreathEvent> kept;
    std::vector<double> kept_swing;
    std::vector<BreathGuess> kept_guesses;
    for (size_t k = 0; k < r.breaths.size(); ++k) {
      if (drop(k)) continue;
      kept.push_back(r.breaths[k]);
      kept_swing.push_back(swing[k]);
      kept_guesses.push_back(guesses[k]);
    }
    const size_t dropped = r.breaths.size() - kept.size();
    r.breaths = std::move(kept);
    swing = std::move(kept_swing);
    guesses = std::move(kept_guesses);
    return dropped;
  };
  // A movement that the spectrum gated out (a transient far beyond the
  // breathing) hides the breaths under it, or makes one of them: what is
  // found there is not counted, and no interval runs across it (eq. 4). It
  // is a movement when it also reaches beyond the breaths' own swing (the
  // median Vt of at least three breaths outside it): breathing that resumes
  // after an apnoea stands out of a scale the apnoea made small, but not out
  // of itself.
  for (const Transient& m : r.spectral.transients) {
    auto inside = [&](const BreathEvent& b) {
      return b.t_peak_s >= m.start_s && b.t_peak_s <= m.end_s;
    };
    std::vector<double> outside_vt;
    for (const BreathEvent& b : r.breaths)
      if (!inside(b)) outside_vt.push_back(b.vt_ml);
    if (outside_vt.size() < 3 || m.excursion <= median(outside_vt)) continue;
    const size_t dropped = drop_breaths([&](size_t k) { return inside(r.breaths[k]); });
    r.artefacts_s.push_back(0.5 * (m.start_s + m.end_s));
    r.warnings.push_back(fmt("movement at t = %.1f–%.1f s", m.start_s, m.end_s) +
                         (dropped == 0
                              ? std::string(": no breath interval counted across it")
                              : fmt(": %.0f ", static_cast<double>(dropped)) +
                                    (dropped == 1 ? "breath" : "breaths") + " in it not counted"));
  }
  if (r.breaths.size() >= 3) {
    std::vector<double> vts;
    for (const auto& b : r.breaths) vts.push_back(b.vt_ml);
    const double limit = o.max_vt_factor * median(vts);
    drop_breaths([&](size_t k) {
      const BreathEvent& b = r.breaths[k];
      if (b.vt_ml <= limit) return false;
      r.artefacts_s.push_back(b.t_peak_s);
      r.warnings.push_back(fmt("motion artefact at t = %.1f s not counted as a breath: %.0f mL",
                               b.t_peak_s, b.vt_ml) +
                           fmt(" against a median of %.1f mL", limit / o.max_vt_factor));
      return true;
    });
  }
  // Every sample of a breath informs its figures: the whole-breath fit
  // replaces the local extremum fits where it succeeds.
  const std::vector<FittedBreath> fits = fit_breaths(curve, guesses, r.noise_ml, o.fit);
  for (size_t k = 0; k < r.breaths.size(); ++k) {
    const FittedBreath& f = fits[k];
    if (!f.ok) continue;
    r.breaths[k] = breath_event(f.t_start_s, f.t_peak_s, f.t_end_s, f.insp_ml, f.exp_ml);
    r.breaths[k].fit_rms_ml = f.fit_rms_ml;
  }
  detail::summarise(r, swing, det.sigma, curve.front().t_s, curve.back().t_s, o);
  if (r.vt_ml)
    if (const auto w = detail::unsettled_flow_warning(fits)) {
      r.flow_unsettled = true;
      r.warnings.push_back(*w);
    }
  return r;
}

}  // namespace breathcam
