#include "breath/detail/breath_fit_start.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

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
  for (const VolumeSample& v : curve)
    if (v.t_s >= ta && v.t_s <= tb) t.push_back(v.t_s), y.push_back(v.volume_ml);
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

}  // namespace breathcam::detail
