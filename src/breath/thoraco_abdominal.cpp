#include "breath/thoraco_abdominal.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "breath/detail/format.h"
#include "io/detail/median.h"

namespace breathcam {
namespace {

using detail::fmt;
using cplx = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;
constexpr int kGrid = 720;  // points per period where the fitted breaths are searched

/// One region's fitted breath without its trend: c[k−1] = a_k − i·b_k, so that
/// v(u) = Σ Re(c_k e^{2πiku}), u in periods from the breath's onset.
struct Harmonics {
  std::vector<cplx> c;
  double operator()(double u) const {
    double v = 0;
    for (size_t k = 1; k <= c.size(); ++k)
      v += std::real(c[k - 1] * std::polar(1.0, 2 * kPi * k * u));
    return v;
  }
};

/// A breath's least squares, both regions on the same design.
struct BreathFit {
  int n = 0;                                    // samples in the breath
  double gap = 0;                               // their longest gap (ends included) ÷ T
  bool ok = false;                              // enough of them, no long gap, full rank
  Harmonics thorax, abdomen;                    // the fitted breaths, trend removed
  Eigen::Matrix2d cov1;                         // (a_1, b_1)'s covariance ÷ σ²
  Eigen::Vector2d first_thorax, first_abdomen;  // (a_1, b_1)
};

/// The breath's fitted harmonics subtracted, a straight line fitted to the
/// samples within ±w of t (the two nearest where fewer lie there), at t: the
/// curve's level there up to the harmonics' value, which is the same at a
/// breath's start and end (one period apart), so only the trend is left in
/// the difference. Without the harmonics (the first pass) the line is biased
/// by the breath's curvature, alike at both ends but for the sample grid.
/// `var` is the level's variance ÷ σ².
std::pair<double, double> level(double& var, const std::vector<RegionalSample>& s, double t,
                                double w, const Harmonics& th, const Harmonics& ab, double t0,
                                double T) {
  auto at = [&](double x) {
    return size_t(std::lower_bound(s.begin(), s.end(), x,
                                   [](const RegionalSample& r, double y) { return r.t_s < y; }) -
                  s.begin());
  };
  size_t lo = at(t - w), hi = lo;
  while (hi < s.size() && s[hi].t_s <= t + w) ++hi;
  if (hi - lo < 2) lo = std::clamp<size_t>(at(t), 1, s.size() - 1) - 1, hi = lo + 2;
  const int m = int(hi - lo);
  Eigen::MatrixXd A(m, 2), r(m, 2);  // the line in (1, t − t), the residuals of both regions
  for (int i = 0; i < m; ++i) {
    const RegionalSample& x = s[lo + i];
    const double u = (x.t_s - t0) / T;
    A.row(i) << 1, x.t_s - t;
    r.row(i) << x.thorax_ml - th(u), x.abdomen_ml - ab(u);
  }
  const Eigen::Matrix2d AtA = A.transpose() * A;
  const Eigen::MatrixXd line = AtA.ldlt().solve(A.transpose() * r);
  var = AtA.inverse()(0, 0);
  return {line(0, 0), line(0, 1)};
}

/// A breath of n samples from `first`, over [t0, t0 + T): the line between the
/// curve's levels at t0 and t0 + T removed, then v = c0 + Σ_k a_k cos 2πku +
/// b_k sin 2πku by least squares, u = (t − t0)/T; the levels are taken again
/// with the harmonics known (twice: the trend's error shrinks by the sample
/// grid's asymmetry each time). The last residuals go into res_t/res_a.
BreathFit fit_breath(const std::vector<RegionalSample>& s, size_t first, int n, double t0, double T,
                     double dt, const PhaseAngleOptions& o, std::vector<double>& res_t,
                     std::vector<double>& res_a) {
  BreathFit f;
  f.n = n;
  if (n < o.min_samples) return f;
  for (int i = 0; i <= n; ++i) {
    const double a = i > 0 ? s[first + i - 1].t_s : t0, b = i < n ? s[first + i].t_s : t0 + T;
    f.gap = std::max(f.gap, (b - a) / T);
  }
  if (f.gap > o.max_gap) return f;
  const int K = std::max(1, std::min(o.harmonics, (n - 3) / 2)), p = 1 + 2 * K;
  Eigen::MatrixXd X(n, p);
  for (int i = 0; i < n; ++i) {
    const double u = (s[first + i].t_s - t0) / T;
    X(i, 0) = 1;
    for (int k = 1; k <= K; ++k) {
      X(i, 2 * k - 1) = std::cos(2 * kPi * k * u);
      X(i, 2 * k) = std::sin(2 * kPi * k * u);
    }
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
  if (qr.rank() < p) return f;  // samples bunched in part of the breath
  // The first harmonic's level is where the trend's error leaks (a line is a
  // sawtooth to the harmonics), and a band of ±T/8 averages the levels' noise.
  const double w = std::max(T / 8, 1.01 * dt);
  Eigen::MatrixXd V(n, 2), beta;
  double var0 = 0, var1 = 0;
  for (int pass = 0; pass < 3; ++pass) {
    const auto [th0, ab0] = level(var0, s, t0, w, f.thorax, f.abdomen, t0, T);
    const auto [th1, ab1] = level(var1, s, t0 + T, w, f.thorax, f.abdomen, t0, T);
    for (int i = 0; i < n; ++i) {
      const double u = (s[first + i].t_s - t0) / T;
      V(i, 0) = s[first + i].thorax_ml - (th1 - th0) * u;
      V(i, 1) = s[first + i].abdomen_ml - (ab1 - ab0) * u;
    }
    beta = qr.solve(V);
    f.thorax.c.clear();
    f.abdomen.c.clear();
    for (int k = 1; k <= K; ++k) {
      f.thorax.c.emplace_back(beta(2 * k - 1, 0), -beta(2 * k, 0));
      f.abdomen.c.emplace_back(beta(2 * k - 1, 1), -beta(2 * k, 1));
    }
  }
  const Eigen::MatrixXd G = (X.transpose() * X).inverse();
  // (a_1, b_1)'s covariance ÷ σ²: the fit's, and the trend's error δ leaking
  // in as −δ times the line u's own fitted (a_1, b_1).
  Eigen::VectorXd u(n);
  for (int i = 0; i < n; ++i) u(i) = (s[first + i].t_s - t0) / T;
  const Eigen::Vector2d leak = qr.solve(u).segment<2>(1);
  f.cov1 = G.block<2, 2>(1, 1) + (var0 + var1) * leak * leak.transpose();
  f.first_thorax = {beta(1, 0), beta(2, 0)};
  f.first_abdomen = {beta(1, 1), beta(2, 1)};
  // Residuals standardised by their leverage: each ~ N(0, σ²) under white noise.
  const Eigen::MatrixXd R = V - X * beta;
  for (int i = 0; i < n; ++i) {
    const double h = X.row(i) * G * X.row(i).transpose();
    if (1 - h < 1e-9) continue;
    res_t.push_back(std::abs(R(i, 0)) / std::sqrt(1 - h));
    res_a.push_back(std::abs(R(i, 1)) / std::sqrt(1 - h));
  }
  f.ok = true;
  return f;
}

/// Peak-to-trough of a fitted breath over one period.
double excursion(const Harmonics& h) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int j = 0; j < kGrid; ++j) {
    const double v = h(double(j) / kGrid);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return hi - lo;
}

/// Chance that noise alone of σ gives a first harmonic this large: χ²₂ survival.
double false_alarm(const Eigen::Vector2d& ab, const Eigen::Matrix2d& cov1, double sigma) {
  const double q = ab.dot(cov1.ldlt().solve(ab)) / (sigma * sigma);
  return std::exp(-q / 2);
}

/// Konno–Mead: abdomen x, thorax y; φ = asin(m/s), 180° − φ for a loop sloping down.
double lissajous_deg(const Harmonics& thorax, const Harmonics& abdomen) {
  std::vector<double> x(kGrid), y(kGrid);
  for (int j = 0; j < kGrid; ++j) {
    x[j] = abdomen(double(j) / kGrid);
    y[j] = thorax(double(j) / kGrid);
  }
  const auto [xlo, xhi] = std::minmax_element(x.begin(), x.end());
  const auto [ylo, yhi] = std::minmax_element(y.begin(), y.end());
  const double xmid = (*xlo + *xhi) / 2, s = *yhi - *ylo;
  // The thorax where the abdomen crosses its midpoint, the crossing refined by bisection.
  double ymin = std::numeric_limits<double>::infinity(), ymax = -ymin;
  for (int j = 0; j < kGrid; ++j) {
    const int j1 = (j + 1) % kGrid;
    if ((x[j] < xmid) == (x[j1] < xmid)) continue;
    double a = double(j) / kGrid, b = double(j + 1) / kGrid;
    const bool rising = x[j] < xmid;
    for (int it = 0; it < 40; ++it) {
      const double m = (a + b) / 2;
      ((abdomen(m) < xmid) == rising ? a : b) = m;
    }
    const double yc = thorax((a + b) / 2);
    ymin = std::min(ymin, yc);
    ymax = std::max(ymax, yc);
  }
  const double phi = std::asin(std::clamp((ymax - ymin) / s, 0.0, 1.0)) * 180 / kPi;
  // The major axis's slope has the sign of cov(x, y) over the loop: Σ ½ Re(conj(Y_k) X_k).
  double cov = 0;
  for (size_t k = 0; k < thorax.c.size(); ++k)
    cov += std::real(std::conj(thorax.c[k]) * abdomen.c[k]);
  return cov < 0 ? 180 - phi : phi;
}

/// The circular cross-correlation's maximum of |R(τ)|, τ in periods, abdomen lagging by τ:
/// R(τ) = Σ ½ Re(C_k e^{2πikτ}), C_k = conj(Y_k)·X_k (Y thorax, X abdomen).
/// Returns the angle before folding, in (−180°, 180°]: 360·τ where R > 0,
/// 180° + 360·τ (wrapped) where R < 0; its absolute value is the folded angle.
double signed_xcorr_deg(const Harmonics& thorax, const Harmonics& abdomen) {
  std::vector<cplx> C;
  for (size_t k = 0; k < thorax.c.size(); ++k)
    C.push_back(0.5 * std::conj(thorax.c[k]) * abdomen.c[k]);
  auto R = [&](double tau, int d) {  // d-th derivative: each term times (2πik)^d
    double v = 0;
    for (size_t k = 1; k <= C.size(); ++k)
      v += std::real(C[k - 1] * std::pow(cplx(0, 2 * kPi * k), d) *
                     std::polar(1.0, 2 * kPi * k * tau));
    return v;
  };
  double best = 0, best_abs = -1;
  for (int j = 0; j < kGrid; ++j) {
    const double tau = double(j) / kGrid - 0.5;
    const double a = std::abs(R(tau, 0));
    if (a > best_abs) best_abs = a, best = tau;
  }
  // Newton on R′ = 0 from the grid's best, kept within a grid step of it.
  double tau = best;
  for (int it = 0; it < 20 && R(tau, 2) != 0; ++it) {
    const double next = tau - R(tau, 1) / R(tau, 2);
    if (std::abs(next - best) > 1.0 / kGrid) break;
    tau = next;
  }
  if (std::abs(R(tau, 0)) < best_abs) tau = best;
  tau -= std::floor(tau + 0.5);      // into [−½, ½)
  const double lag_deg = 360 * tau;  // [−180, 180)
  if (R(tau, 0) >= 0) return lag_deg == -180 ? 180 : lag_deg;
  const double a = 180 + lag_deg;  // (0, 360)
  return a > 180 ? a - 360 : a;
}

void check(const std::vector<RegionalSample>& s, const std::vector<std::pair<double, double>>& b,
           const PhaseAngleOptions& o) {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("thoraco_abdominal_phase: " + what);
  };
  if (!(o.asynchronous_deg >= 0 && o.asynchronous_deg <= o.paradoxical_deg &&
        o.paradoxical_deg <= 180))
    fail(fmt("need 0 ≤ asynchronous_deg ≤ paradoxical_deg ≤ 180, got %g and %g", o.asynchronous_deg,
             o.paradoxical_deg));
  if (o.min_samples < 5)
    fail(fmt("min_samples %g < 5 (level, 1st harmonic, 2 residuals)", o.min_samples));
  if (o.harmonics < 1) fail(fmt("harmonics %g < 1", o.harmonics));
  if (!(o.max_gap > 0 && o.max_gap <= 1)) fail(fmt("max_gap %g not in (0, 1]", o.max_gap));
  if (!(o.max_false_alarm > 0 && o.max_false_alarm < 1))
    fail(fmt("max_false_alarm %g not in (0, 1)", o.max_false_alarm));
  for (size_t i = 0; i < s.size(); ++i) {
    if (!std::isfinite(s[i].t_s) || !std::isfinite(s[i].thorax_ml) ||
        !std::isfinite(s[i].abdomen_ml))
      fail(fmt("sample %g is not finite", i));
    if (i > 0 && !(s[i].t_s > s[i - 1].t_s))
      fail(fmt("sample %g (t = %g s) is not after the one before it", i, s[i].t_s));
  }
  for (size_t i = 0; i < b.size(); ++i) {
    if (!std::isfinite(b[i].first) || !std::isfinite(b[i].second) || !(b[i].second > b[i].first))
      fail(fmt("breath %g (t_start %g s) does not end after its start", i, b[i].first));
    if (i > 0 && b[i].first < b[i - 1].second)
      fail(fmt("breath %g starts (t = %g s) before the one before it ends", i, b[i].first));
  }
}

}  // namespace

const char* phase_relation_name(PhaseRelation r) {
  switch (r) {
    case PhaseRelation::Synchronous:
      return "synchronous";
    case PhaseRelation::Asynchronous:
      return "asynchronous";
    case PhaseRelation::Paradoxical:
      return "paradoxical";
  }
  return "?";
}

PhaseRelation phase_relation(double angle_deg, const PhaseAngleOptions& o) {
  return angle_deg > o.paradoxical_deg    ? PhaseRelation::Paradoxical
         : angle_deg > o.asynchronous_deg ? PhaseRelation::Asynchronous
                                          : PhaseRelation::Synchronous;
}

std::vector<BreathPhase> thoraco_abdominal_phase(
    const std::vector<RegionalSample>& samples,
    const std::vector<std::pair<double, double>>& breaths, const PhaseAngleOptions& o) {
  check(samples, breaths, o);
  // First pass: every breath's fit, and the residuals that give each region's σ.
  std::vector<BreathFit> fits;
  std::vector<double> res_t, res_a, dts;
  for (size_t i = 1; i < samples.size(); ++i) dts.push_back(samples[i].t_s - samples[i - 1].t_s);
  const double dt = detail::median(dts);
  for (const auto& [t0, t1] : breaths) {
    const auto lo = std::lower_bound(samples.begin(), samples.end(), t0,
                                     [](const RegionalSample& r, double t) { return r.t_s < t; });
    auto hi = lo;
    while (hi != samples.end() && hi->t_s < t1) ++hi;
    fits.push_back(fit_breath(samples, size_t(lo - samples.begin()), int(hi - lo), t0, t1 - t0, dt,
                              o, res_t, res_a));
  }
  // A floor at round-off of the curves' magnitude: noise-free curves have σ ≈ 0.
  double scale = 0;
  for (const RegionalSample& r : samples)
    scale = std::max({scale, std::abs(r.thorax_ml), std::abs(r.abdomen_ml)});
  const double floor = std::max(1e-9 * scale, 1e-300);
  const double sigma_t = std::max(detail::median(res_t) / 0.6745, floor);
  const double sigma_a = std::max(detail::median(res_a) / 0.6745, floor);

  std::vector<BreathPhase> out;
  for (size_t i = 0; i < breaths.size(); ++i) {
    const BreathFit& f = fits[i];
    BreathPhase b;
    b.t_start_s = breaths[i].first;
    b.t_end_s = breaths[i].second;
    b.samples = f.n;
    if (f.n < o.min_samples) {
      b.note = fmt("%g samples, fewer than %g", f.n, o.min_samples);
    } else if (!f.ok) {
      b.note = f.gap > o.max_gap ? fmt("%g samples with a gap of %.2g of the breath", f.n, f.gap)
                                 : fmt("%g samples that do not determine the fit", f.n);
    } else {
      b.thorax_ml = excursion(f.thorax);
      b.abdomen_ml = excursion(f.abdomen);
      const double fa_t = false_alarm(f.first_thorax, f.cov1, sigma_t);
      const double fa_a = false_alarm(f.first_abdomen, f.cov1, sigma_a);
      if (fa_t > o.max_false_alarm || fa_a > o.max_false_alarm) {
        const bool thorax = fa_t > o.max_false_alarm;
        b.note = std::string(thorax ? "thorax" : "abdomen") +
                 fmt(" barely moves: its breath as likely as %.2g from noise (σ %.2g mL)",
                     thorax ? fa_t : fa_a, thorax ? sigma_t : sigma_a);
      } else {
        b.lissajous_deg = lissajous_deg(f.thorax, f.abdomen);
        b.signed_deg = signed_xcorr_deg(f.thorax, f.abdomen);
        b.xcorr_deg = std::abs(*b.signed_deg);
        b.phase_deg = b.xcorr_deg;
        b.relation = phase_relation(*b.phase_deg, o);
      }
    }
    out.push_back(std::move(b));
  }
  return out;
}

}  // namespace breathcam
