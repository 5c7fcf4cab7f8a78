#include "breath/detail/breath_fit_start.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

namespace breathcam::detail {

GridStart grid_start(const std::vector<VolumeSample>& curve, const BreathGuess& g,
                     const BreathGuess* prev, double dt, FlowProfile flow, double pause,
                     bool cosine_fall) {
  std::vector<Shape> shapes;
  switch (flow) {
    case FlowProfile::Auto:
      shapes = {Shape{0, 0, 0, 0}, Shape{3, 0, 0, 0}, Shape{0, 1, 0, 0}};
      break;
    case FlowProfile::Constant:
      shapes = {Shape{0, 0, 0, 0}};
      break;
    case FlowProfile::Decelerating:
      shapes = {Shape{0, 0, 0, 0}, Shape{3, 0, 0, 0}};
      break;
    case FlowProfile::Sinusoidal:
      shapes = {Shape{0, 1, 0, 0}};
      break;
  }
  // A pause is a ventilator's setting: paused starts keep to its flows.
  if (pause > 0)
    shapes.erase(
        std::remove_if(shapes.begin(), shapes.end(), [](const Shape& s) { return s[kMix] > 0; }),
        shapes.end());
  for (Shape& s : shapes) s[kPause] = pause, s[kFall] = cosine_fall ? 1 : 0;
  const double period = g.t_end_s - g.t_start_s;
  const double ta =
      prev ? prev->t_peak_s + 0.1 * (prev->t_end_s - prev->t_peak_s) : g.t_start_s - 0.3 * period;
  const double tb = g.t_end_s - 0.05 * period;
  std::vector<double> t, y;
  const auto [first, end] = samples_within(curve, ta, tb);
  for (auto v = first; v != end; ++v) t.push_back(v->t_s), y.push_back(v->volume_ml);
  const int n = static_cast<int>(t.size());
  GridStart best;
  if (n < 8) return best;
  double ymean = 0;
  for (double v : y) ymean += v / n;
  double yy = 0;
  for (double& v : y) v -= ymean, yy += v * v;
  // The share of an expiration's volume still to go, s after its start.
  const auto to_go = [cosine_fall](double s, double tau) {
    return cosine_fall ? 1 - sinusoidal(std::min(s / tau, 1.0)) : std::exp(-s / tau);
  };
  auto evaluate = [&](double t0, double tp, double tau, const Shape& shape) {
    Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
    Eigen::Vector4d b = Eigen::Vector4d::Zero();
    const double q = to_go(t0 - ta, tau), ti = tp - t0;
    for (int i = 0; i < n; ++i) {
      Eigen::Vector4d phi;
      if (t[i] < t0) {
        phi << 1, to_go(t[i] - ta, tau), 0, 0;
      } else if (t[i] < tp) {
        phi << 1, q, inspiratory_shape((t[i] - t0) / ti, shape.data()), 0;
      } else {
        const double r = to_go(t[i] - tp, tau);
        phi << r, q * r, r, 1 - r;
      }
      M += phi * phi.transpose();
      b += phi * y[i];
    }
    const Eigen::Vector4d c = M.ldlt().solve(b);
    if (!c.allFinite()) return;
    const double sse = yy - b.dot(c);
    if (best.ok && !(sse < best.sse)) return;
    best = {t0, ti, tau, c[0] + c[1] * q + ymean, c[2], c[3] + ymean, sse, shape, true};
  };
  auto search = [&](double t0_lo, double t0_hi, double tp_lo, double tp_hi, double step,
                    const std::vector<double>& taus, const std::vector<Shape>& shapes) {
    for (double t0 = t0_lo; t0 <= t0_hi; t0 += step)
      for (double tp = std::max(tp_lo, t0 + 2 * dt); tp <= tp_hi; tp += step)
        for (double tau : taus)
          for (const Shape& shape : shapes) evaluate(t0, tp, tau, shape);
  };
  // Onset and peak within ±0.3 period of the guesses (which at SNR 5 are
  // off by up to 0.25 period), in about 20 steps each.
  const double reach = 0.3 * period;
  const double coarse = std::max(dt, 2 * reach / 20);
  search(std::max(t[0] + 2 * dt, g.t_start_s - reach),
         std::min(t[n - 1] - 6 * dt, g.t_start_s + reach),
         std::max(t[0] + 4 * dt, g.t_peak_s - reach),
         std::min(t[n - 1] - 3 * dt, g.t_peak_s + reach), coarse,
         cosine_fall ? std::vector<double>{0.3 * period, 0.45 * period, 0.6 * period, 0.75 * period,
                                           0.9 * period}
                     : std::vector<double>{0.1, 0.25, 0.5, 1.0, 2.0},
         shapes);
  if (!best.ok) return best;
  const GridStart c = best;
  const double fall = cosine_fall ? 1 : 0;
  search(c.t0 - coarse, c.t0 + coarse, c.t0 + c.ti - coarse, c.t0 + c.ti + coarse,
         std::max(dt / 4, coarse / 6),
         cosine_fall ? std::vector<double>{0.9 * c.tau, c.tau, 1.1 * c.tau}
                     : std::vector<double>{0.7 * c.tau, c.tau, 1.4 * c.tau},
         c.shape[kMix] > 0 || flow == FlowProfile::Constant
             ? std::vector<Shape>{c.shape}
             : std::vector<Shape>{Shape{std::max(0.0, c.shape[kKappa] - 1.5), 0, pause, fall},
                                  c.shape, Shape{c.shape[kKappa] + 1.5, 0, pause, fall}});
  return best;
}

std::pair<std::vector<VolumeSample>::const_iterator, std::vector<VolumeSample>::const_iterator>
samples_within(const std::vector<VolumeSample>& curve, double ta, double tb) {
  const auto by_time = [](const VolumeSample& a, double t) { return a.t_s < t; };
  const auto a = std::lower_bound(curve.begin(), curve.end(), ta, by_time);
  const auto b = std::upper_bound(a, curve.end(), tb,
                                  [](double t, const VolumeSample& s) { return t < s.t_s; });
  return {a, b};
}

void start_run(const std::vector<VolumeSample>& curve, const std::vector<BreathGuess>& guesses,
               size_t first_guess, int m, double dt, double pause, bool cosine_fall,
               const BreathFitOptions& o, Params& p, Shape& shape) {
  p.assign(m + 1, {});
  std::vector<Shape> shapes;
  for (int j = 0; j < m; ++j) {
    const BreathGuess& g = guesses[first_guess + j];
    const GridStart gs = grid_start(curve, g, j > 0 ? &guesses[first_guess + j - 1] : nullptr, dt,
                                    o.flow, pause, cosine_fall);
    auto& q = p[j];
    q.fill(0);
    if (gs.ok) {
      q[kT0] = gs.t0;
      q[kLogTi] = std::log(gs.ti);
      q[kLevel] = gs.level;
      q[kRise] = gs.rise;
      q[kAsymptote] = gs.asymptote;
      q[kLogTau] = std::log(gs.tau);
      shapes.push_back(gs.shape);
    } else {
      q[kT0] = g.t_start_s;
      q[kLogTi] = std::log(std::max(1e-3, g.t_peak_s - g.t_start_s));
      q[kLevel] = g.v_start;
      q[kRise] = g.v_peak - g.v_start;
      // 95 % done (an exponential), or done (a cosine fall), by the guessed end
      q[kLogTau] = std::log(std::max(1e-3, g.t_end_s - g.t_peak_s) / (cosine_fall ? 1 : 3));
      q[kAsymptote] = g.v_end - 0.05 * (g.v_peak - g.v_end);
    }
  }
  shape = {0, o.flow == FlowProfile::Sinusoidal ? 1.0 : 0.0, pause, cosine_fall ? 1.0 : 0.0};
  if (o.flow != FlowProfile::Sinusoidal) {
    size_t votes = 0;
    for (const Shape& a : shapes) {
      const size_t c = std::count(shapes.begin(), shapes.end(), a);
      if (c > votes) votes = c, shape = a;
    }
    // Off the bound κ ≥ 0, where a projected first step can leave the basin.
    if (o.flow != FlowProfile::Constant) shape[kKappa] = std::max(shape[kKappa], 0.05);
  }
  const BreathGuess& last = guesses[first_guess + m - 1];
  // The previous expiration's tail: towards just below the first onset's
  // level, or (a cosine fall) from a peak like the first breath's.
  p[0][kSlope] =
      cosine_fall ? p[0][kLevel] + p[0][kRise] : p[0][kLevel] - 0.05 * std::abs(p[0][kRise]);
  p[0][kLogTail] = p[0][kLogTau];
  // The last trough: where the last breath's started expiration, then the
  // next inspiration (as its own), fit the samples best, by a scan.
  p[m].fill(0);
  {
    const auto& q = p[m - 1];
    const double ti = std::exp(q[kLogTi]), tp = q[kT0] + ti;
    const double lo = tp + 0.3 * (last.t_end_s - tp), hi = last.t_end_s + 0.25 * ti;
    const auto [first, end] = samples_within(curve, tp, hi);
    double best = std::numeric_limits<double>::infinity();
    for (double t0 = lo; t0 <= hi; t0 += dt / 4) {
      const double level = breath_value(q.data(), shape.data(), t0);
      // The rise, by least squares on the samples after t0 (within the window).
      double sgy = 0, sgg = 0, ss = 0;
      for (auto it = first; it != end; ++it) {
        const VolumeSample& v = *it;
        if (v.t_s < t0) {
          const double d = breath_value(q.data(), shape.data(), v.t_s) - v.volume_ml;
          ss += d * d;
        } else {
          const double g = inspiratory_shape(std::min((v.t_s - t0) / ti, 1.0), shape.data());
          sgy += g * (v.volume_ml - level), sgg += g * g;
        }
      }
      const double rise = sgg > 0 ? sgy / sgg : 0;
      for (auto it = first; it != end; ++it) {
        const VolumeSample& v = *it;
        if (v.t_s < t0) continue;
        const double g = inspiratory_shape(std::min((v.t_s - t0) / ti, 1.0), shape.data());
        const double d = level + rise * g - v.volume_ml;
        ss += d * d;
      }
      if (ss < best) best = ss, p[m][kT0] = t0, p[m][kLevel] = level, p[m][kSlope] = rise;
    }
    if (!std::isfinite(best)) {
      p[m][kT0] = last.t_end_s;
      p[m][kLevel] = last.v_end;
      p[m][kSlope] = last.v_peak - last.v_end;
    }
  }
}

}  // namespace breathcam::detail
