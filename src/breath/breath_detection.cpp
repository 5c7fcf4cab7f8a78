#include <algorithm>
#include <cmath>
#include <limits>

#include "breath/detail/detection.h"
#include "io/detail/median.h"

namespace breathcam::detail {

namespace {

// Alternating troughs and peaks of s, each confirmed once s moves `delta` away
// from it (Billauer's peakdet). Starts with a trough.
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

// The detection filter: smooth() with half-width h, then, where the rate is
// known, minus its moving mean over one breath period (m samples): a
// band-pass around the breathing rate. The moving mean's response is zero at
// the rate and its harmonics, so the breath passes whole while drift and the
// noise below the rate do not.
struct Filter {
  int h = 1;
  int m = 0;  ///< samples of the moving mean; 0: none
};

double box_response(int m, double f, double dt) {
  const double x = M_PI * f * dt;
  return std::abs(std::sin(x)) < 1e-12 ? 1.0 : std::sin(m * x) / (m * std::sin(x));
}

double response(const Filter& F, double f, double dt) {
  const double b = box_response(2 * F.h + 1, f, dt);
  return b * b * (F.m > 0 ? 1 - box_response(F.m, f, dt) : 1.0);
}

// The factor by which the filter scales the noise's σ (its white σ
// measured between neighbours): the rms of its response over frequency,
// weighted by the noise's spectrum.
double noise_gain(const Filter& F, double dt, const SampleNoise& noise) {
  const int K = 2048;
  double sum = 0;
  for (int k = 0; k < K; ++k) {
    const double x = (k + 0.5) / K;  // of the Nyquist rate
    const double r = response(F, x * 0.5 / dt, dt);
    sum += r * r * noise.relative_density(M_PI * x);
  }
  return std::sqrt(sum / K);
}

// The detection filter for this curve: at least smooth_s. Where the rate is
// known and the noise asks for more, the band-pass whose smoothing is the
// least that lifts the breath (its spectral amplitude) to detection_snr × the
// filtered noise, or, where none does, the one that lifts it most, within
// max_smooth_cycles of the period.
Filter detection_filter(double dt, const SampleNoise& sample, const RateEstimate& rate,
                        const BreathOptions& o) {
  const double noise = sample.sigma;
  Filter F;
  F.h = std::max(1, static_cast<int>(std::lround(0.5 * o.smooth_s / dt)));
  if (!rate.rate_bpm) return F;
  const double f0 = *rate.rate_bpm / 60;
  F.m = 2 * static_cast<int>(std::lround(0.5 / f0 / dt)) + 1;
  if (!(noise > 0)) return F;
  const int h_max =
      std::max(F.h, static_cast<int>(std::floor((o.max_smooth_cycles / f0 / dt - 1) / 2)));
  Filter best = F;
  double best_snr = -1;
  for (Filter c = F; c.h <= h_max; ++c.h) {
    const double snr = rate.amplitude * response(c, f0, dt) / (noise * noise_gain(c, dt, sample));
    if (snr > best_snr) best = c, best_snr = snr;
    if (snr >= o.detection_snr) break;
  }
  // A curve clean enough for the least smoothing is detected as it is.
  if (best.h == F.h) best.m = 0;
  return best;
}

// Peaks (troughs) closer together than min_sep samples are one breath: the
// lower peak (the higher trough) and the shallower of the extrema beside it
// go, until none are that close. Alternation is kept.
std::vector<Extremum> merge_close(const std::vector<double>& s, std::vector<Extremum> e,
                                  double min_sep) {
  for (;;) {
    int worst = -1;  // the extremum to drop: the weakest of any close pair
    double worst_v = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k + 2 < e.size(); ++k) {
      if (e[k + 2].i - e[k].i >= min_sep) continue;
      const double sign = e[k].peak ? 1 : -1;
      const size_t weak = sign * s[e[k].i] < sign * s[e[k + 2].i] ? k : k + 2;
      const double v = sign * s[e[weak].i] - sign * s[e[k + 1].i];  // its swing to the middle
      if (v < worst_v) worst_v = v, worst = static_cast<int>(weak);
    }
    if (worst < 0) return e;
    // With it goes the neighbour that leaves the deeper swing: for a peak,
    // the higher of its two troughs.
    const size_t w = static_cast<size_t>(worst);
    size_t other = w + 1;
    if (w > 0 && w + 1 < e.size()) {
      const double sign = e[w].peak ? 1 : -1;
      other = sign * s[e[w - 1].i] > sign * s[e[w + 1].i] ? w - 1 : w + 1;
    } else if (w + 1 >= e.size()) {
      other = w - 1;
    }
    e.erase(e.begin() + std::max(w, other));
    e.erase(e.begin() + std::min(w, other));
  }
}

}  // namespace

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

std::vector<double> minus_moving_mean(const std::vector<double>& x, int h) {
  const int n = static_cast<int>(x.size());
  std::vector<double> prefix(n + 1, 0.0), out(n);
  for (int i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + x[i];
  for (int i = 0; i < n; ++i) {
    const int a = std::max(0, i - h), b = std::min(n - 1, i + h);
    out[i] = x[i] - (prefix[b + 1] - prefix[a]) / (b - a + 1);
  }
  return out;
}

double kernel_norm(int h) {
  std::vector<double> delta(4 * h + 1, 0.0);
  delta[2 * h] = 1;
  double w2 = 0;
  for (double w : smooth(delta, h)) w2 += w * w;
  return std::sqrt(w2);
}

Detection detect_extrema(const Uniform& u, const SampleNoise& noise, const RateEstimate& rate,
                         const BreathOptions& o) {
  Detection d;
  const Filter F = detection_filter(u.dt, noise, rate, o);
  d.h = F.h;
  d.band_pass = F.m > 0;
  d.s = smooth(u.v, F.h);
  // White noise through the smoothing alone: its kernel's norm, exactly.
  d.sigma = noise.sigma * (noise.rho > 0 ? noise_gain(F, u.dt, noise) : kernel_norm(F.h));
  if (F.m > 0) {
    d.s = minus_moving_mean(d.s, F.m / 2);  // m = 2h + 1
    d.sigma = noise.sigma * noise_gain(F, u.dt, noise);
  }
  const std::vector<double>& s = d.s;

  // A first pass against the noise, a second against the breaths' own size.
  const double delta1 = std::max(o.min_prominence_sigma * d.sigma, 1e-9);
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
  if (rate.rate_bpm)
    ext = merge_close(s, std::move(ext), o.min_separation_cycles * 60 / *rate.rate_bpm / u.dt);

  d.extrema = std::move(ext);
  return d;
}

}  // namespace breathcam::detail
