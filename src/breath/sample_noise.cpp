#include "breath/sample_noise.h"

#include <algorithm>
#include <cmath>

#include "io/detail/median.h"

namespace breathcam {

namespace {

// Each recorded sample against the line through its neighbours L samples
// away, with the timestamps' weights, normalised to the noise's σ when it is white.
std::vector<double> residuals(const std::vector<VolumeSample>& curve, size_t L) {
  std::vector<double> e;
  for (size_t i = L; i + L < curve.size(); ++i) {
    const double span = curve[i + L].t_s - curve[i - L].t_s;
    const double a = (curve[i + L].t_s - curve[i].t_s) / span, b = 1 - a;
    e.push_back((curve[i].volume_ml - a * curve[i - L].volume_ml - b * curve[i + L].volume_ml) /
                std::sqrt(1 + a * a + b * b));
  }
  return e;
}

double robust_sigma(const std::vector<double>& e) {
  std::vector<double> a(e.size());
  for (size_t i = 0; i < e.size(); ++i) a[i] = std::abs(e[i]);
  return detail::median(a) / 0.6745;
}

// The mean square of e winsorised at 3.5 robust σ.
double winsorised_variance(const std::vector<double>& e) {
  const double c = 3.5 * robust_sigma(e);
  double s = 0;
  for (double v : e) s += std::min(v * v, c * c);
  return s / static_cast<double>(e.size());
}

// Var(e_L) ÷ the marginal variance for AR(1) noise of lag-1 correlation rho
// (uniform samples): 1.5 − 2ρᴸ + ρ²ᴸ/2 (1.5 for white noise).
double g(double rho, int L) {
  return 1.5 - 2 * std::pow(rho, L) + 0.5 * std::pow(rho, 2 * L);
}

// The lag compared with lag 1, and the relative standard error × √n of the
// two residual variances' ratio (measured: 2.0–2.4 on Gaussian AR(1) noise,
// ρ 0–0.9, 975 samples).
constexpr int kLag = 3;
constexpr double kRatioRelativeError = 2.3;

}  // namespace

double sample_noise_sigma(const std::vector<VolumeSample>& curve) {
  return curve.size() < 3 ? 0 : robust_sigma(residuals(curve, 1));
}

double SampleNoise::relative_density(double omega) const {
  if (!(rho > 0)) return 1;
  // AR(1) of innovation variance q²: density q² / (1 − 2ρ cos ω + ρ²); the
  // lag-1 residuals see σ² = s² g(1) / 1.5 of its marginal s² = q² / (1 − ρ²).
  return 1.5 * (1 - rho * rho) / (g(rho, 1) * (1 - 2 * rho * std::cos(omega) + rho * rho));
}

SampleNoise sample_noise(const std::vector<VolumeSample>& curve,
                         const std::vector<SpectralLine>& lines, const SampleNoiseOptions& o) {
  SampleNoise r;
  r.sigma = sample_noise_sigma(curve);
  if (curve.size() < 16 || !(r.sigma > 0)) return r;
  const int L = kLag;
  const std::vector<double> e1 = residuals(curve, 1), eL = residuals(curve, L);
  double v1 = winsorised_variance(e1), vL = winsorised_variance(eL);
  // The breath's own share of the residuals, taken out.
  double dt = 0;
  for (size_t k = 1; k < curve.size(); ++k) dt += curve[k].t_s - curve[k - 1].t_s;
  dt /= static_cast<double>(curve.size() - 1);
  auto leak = [&](int lag) {
    double sum = 0;
    for (const SpectralLine& line : lines) {
      const double gain = 1 - std::cos(lag * 2 * M_PI * line.f_hz * dt);
      sum += line.variance * gain * gain / 1.5;
    }
    return sum;
  };
  const bool coarse = !lines.empty() && lines.front().f_hz * dt * o.coarse_samples_per_period > 1;
  if (!(v1 > 0) || leak(L) > (coarse ? o.coarse_max_leakage : o.max_leakage) * vL) return r;
  v1 -= leak(1), vL -= leak(L);
  if (!(v1 > 0)) return r;
  const double n = static_cast<double>(eL.size());
  const double ratio = vL / v1 * (1 - o.confidence_z * kRatioRelativeError / std::sqrt(n));
  if (!(ratio > 1)) return r;
  // g(L) / g(1) rises from 1 at ρ 0 (2.9 at 0.9): bisect up to 0.9.
  double lo = 0, hi = 0.9;
  if (ratio >= g(hi, L) / g(hi, 1)) {
    r.rho = hi;
    return r;
  }
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(mid, L) / g(mid, 1) < ratio ? lo : hi) = mid;
  }
  r.rho = 0.5 * (lo + hi);
  return r;
}

}  // namespace breathcam
