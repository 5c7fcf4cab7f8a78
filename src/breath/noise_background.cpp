#include "breath/detail/noise_background.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace breathcam::detail {

double NoiseBackground::operator()(double f) const {
  return white * (shape ? shape(f) : 1.0) +
         (c > 0 ? c * std::pow(std::max(f, 1e-12) / f_ref, -alpha) : 0.0);
}

namespace {

// The Whittle fit at one alpha over the bins kept, S = w h + c g: w and c
// by iteratively reweighted least squares (the likelihood's stationarity
// conditions Σ (P − S) / S² · [h, g] = 0 are weighted normal equations), both
// kept ≥ 0. Returns the negative log-likelihood Σ log S + P / S.
double fit_at_alpha(const std::vector<double>& power, const std::vector<int>& bins,
                    const std::vector<double>& h, const std::vector<double>& g,
                    NoiseBackground& b) {
  double mean = 0;
  for (int k : bins) mean += power[k];
  mean /= bins.size();
  double w = 0.5 * mean, c = 0.5 * mean;
  for (int iter = 0; iter < 30; ++iter) {
    double s11 = 0, s12 = 0, s22 = 0, r1 = 0, r2 = 0;
    for (size_t j = 0; j < bins.size(); ++j) {
      const double s = std::max(w * h[j] + c * g[j], 1e-300), q = 1 / (s * s), p = power[bins[j]];
      s11 += q * h[j] * h[j], s12 += q * h[j] * g[j], s22 += q * g[j] * g[j];
      r1 += q * h[j] * p, r2 += q * g[j] * p;
    }
    const double det = s11 * s22 - s12 * s12;
    double nw = det > 0 ? (r1 * s22 - r2 * s12) / det : r1 / s11;
    double nc = det > 0 ? (r2 * s11 - r1 * s12) / det : 0;
    if (nw < 0) nw = 0, nc = r2 / s22;
    if (nc < 0) nc = 0, nw = r1 / s11;
    const bool done = std::abs(nw - w) + std::abs(nc - c) <= 1e-9 * (w + c);
    w = nw, c = nc;
    if (done) break;
  }
  b.white = w, b.c = c;
  double nll = 0;
  for (size_t j = 0; j < bins.size(); ++j) {
    const double s = std::max(w * h[j] + c * g[j], 1e-300);
    nll += std::log(s) + power[bins[j]] / s;
  }
  return nll;
}

}  // namespace

NoiseBackground fit_noise_background(const std::vector<double>& power, double df, int k0, int k1,
                                     const NoiseBackgroundOptions& o,
                                     std::function<double(double)> shape) {
  NoiseBackground best;
  best.shape = std::move(shape);
  k0 = std::max(k0, 1);
  k1 = std::min(k1, static_cast<int>(power.size()) - 1);
  if (k1 < k0) return best;
  best.f_ref = std::sqrt(k0 * df * k1 * df);  // mid-band (geometric): c is the power there
  std::vector<char> trimmed(power.size(), 0);
  // Peaks out before the first fit too, against a running median over k/1.5…1.5k
  // (as a mean: ÷ ln 2): a strong rhythm's comb of harmonics would otherwise
  // lift the first fit to itself, and nothing would stand out of it.
  {
    std::vector<double> w;
    for (int k = k0; k <= k1; ++k) {
      w.assign(power.begin() + std::max(k0, static_cast<int>(k / 1.5)),
               power.begin() + std::min(k1, static_cast<int>(k * 1.5)) + 1);
      std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
      if (power[k] > o.trim * w[w.size() / 2] / std::log(2.0))
        for (int j = std::max(k0, k - o.trim_halfwidth); j <= std::min(k1, k + o.trim_halfwidth);
             ++j)
          trimmed[j] = 1;
    }
  }
  for (int round = 0; round <= o.trim_rounds; ++round) {
    std::vector<int> bins;
    for (int k = k0; k <= k1; ++k)
      if (!trimmed[k]) bins.push_back(k);
    if (bins.size() < 8) break;
    double best_nll = std::numeric_limits<double>::infinity();
    NoiseBackground fit = best;
    std::vector<double> g(bins.size()), h(bins.size(), 1.0);
    if (best.shape)
      for (size_t j = 0; j < bins.size(); ++j) h[j] = best.shape(bins[j] * df);
    for (double alpha = 0; alpha <= o.max_alpha + 1e-9; alpha += 0.1) {
      for (size_t j = 0; j < bins.size(); ++j) g[j] = std::pow(bins[j] * df / best.f_ref, -alpha);
      NoiseBackground b = best;
      b.alpha = alpha;
      const double nll = fit_at_alpha(power, bins, h, g, b);
      if (nll < best_nll) best_nll = nll, fit = b;
    }
    fit.bins_used = static_cast<int>(bins.size());
    best = fit;
    // Peaks out (a rhythm and its harmonics), then fit again.
    bool any = false;
    for (int k = k0; k <= k1; ++k)
      if (!trimmed[k] && power[k] > o.trim * best(k * df)) {
        any = true;
        for (int j = std::max(k0, k - o.trim_halfwidth); j <= std::min(k1, k + o.trim_halfwidth);
             ++j)
          trimmed[j] = 1;
      }
    if (!any) break;
  }
  return best;
}

}  // namespace breathcam::detail
