#include "breath/rate_estimate.h"

#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>

#include "breath/detail/detection.h"
#include "breath/detail/format.h"
#include "breath/detail/noise_background.h"
#include "breath/detail/uniform.h"
#include "breath/sample_noise.h"
#include "io/detail/median.h"

namespace breathcam {

using detail::fmt;

RateEstimate estimate_rate(const std::vector<VolumeSample>& curve, const RateOptions& o) {
  RateEstimate r;
  r.noise.sigma = sample_noise_sigma(curve);  // white until the spectrum says more
  if (curve.size() < 8) {
    r.note = "too few samples for a spectrum";
    return r;
  }
  const detail::Uniform u = detail::resample(curve);
  const int n = static_cast<int>(u.v.size());
  const double span = n * u.dt;
  // The whole band or nothing: two cycles of its slowest rate in the curve,
  // less 5 % (a monitor's 30 s window, its samples jittered), since a band
  // cut short from below would take a slow breath's harmonic for its rate;
  // and well below the Nyquist rate.
  const double f_lo = o.min_bpm / 60;
  const double f_hi = std::min(o.max_bpm / 60, 0.4 / u.dt);
  if (span < 0.95 * 2 / f_lo || !(f_hi > 1.5 * f_lo)) {
    r.note = fmt("the curve (%.1f s at %.1f Hz) is too short or too coarse for a spectral rate",
                 span, 1 / u.dt);
    return r;
  }
  r.searched = true;

  // Drift out: a least-squares line, then a moving mean over two periods of
  // the band's slowest rate (it passes the band, it stops slow posture drift).
  std::vector<double> x = u.v;
  {
    double st = 0, sv = 0, stt = 0, stv = 0;
    for (int i = 0; i < n; ++i) st += i, sv += x[i], stt += double(i) * i, stv += i * x[i];
    const double den = n * stt - st * st;
    const double b = den > 0 ? (n * stv - st * sv) / den : 0, a = (sv - b * st) / n;
    for (int i = 0; i < n; ++i) x[i] -= a + b * i;
  }
  x = detail::minus_moving_mean(x, static_cast<int>(std::lround(1 / (o.min_bpm / 60) / u.dt)));
  // A movement of the patient is a short excursion far larger than any
  // breath; its power spreads over the band and can cancel the breath's own,
  // or lift the band's low end above a breath's fundamental. Samples whose
  // lightly smoothed value lies beyond transient_mads × the curve's robust
  // scale, and the second around them, are zeroed (a gap), as long as that
  // is a small part of the curve (a fifth); at 1.25 × transient_mads, only a
  // brief one (transient_max_share): breathing that resumes after a long
  // pause also stands far above a scale that the pause has made small.
  {
    const std::vector<double> s1 =
        detail::smooth(x, std::max(1, static_cast<int>(std::lround(0.25 / u.dt))));
    std::vector<double> a(n);
    for (int i = 0; i < n; ++i) a[i] = std::abs(s1[i]);
    const double scale = 1.4826 * detail::median(a);
    const int pad = static_cast<int>(std::lround(1.0 / u.dt));
    auto gate_at = [&](double mads, double max_share) {
      std::vector<char> gate(n, 0);
      for (int i = 0; i < n; ++i)
        if (a[i] > mads * scale)
          for (int j = std::max(0, i - pad); j <= std::min(n - 1, i + pad); ++j) gate[j] = 1;
      int gated = 0;
      for (char g : gate) gated += g;
      if (gated == 0 || gated > max_share * n) return false;
      for (int i = 0; i < n; ++i) {
        if (!gate[i]) continue;
        x[i] = 0;
        if (i == 0 || !gate[i - 1]) r.transients.push_back({u.t(i), u.t(i), 0});
        r.transients.back().end_s = u.t(i);
        r.transients.back().excursion = std::max(r.transients.back().excursion, a[i]);
      }
      r.transient_s = gated * u.dt;
      return true;
    };
    if (!gate_at(1.25 * o.transient_mads, 0.2)) gate_at(o.transient_mads, o.transient_max_share);
  }

  // Hann-windowed periodogram, zero-padded 8× so that peaks fall between bins finely.
  int nfft = 1;
  while (nfft < 8 * n) nfft *= 2;
  std::vector<double> in(nfft, 0.0);
  double wsum = 0, w2sum = 0;
  for (int i = 0; i < n; ++i) {
    const double w = 0.5 - 0.5 * std::cos(2 * M_PI * (i + 0.5) / n);
    in[i] = w * x[i];
    wsum += w;
    w2sum += w * w;
  }
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> X;
  fft.fwd(X, in);
  const double df = 1 / (nfft * u.dt);
  const int k_lo = static_cast<int>(std::ceil(f_lo / df)), k_hi = static_cast<int>(f_hi / df);
  auto power = [&](int k) { return std::norm(X[k]); };
  auto local_max = [&](int k) { return power(k) >= power(k - 1) && power(k) >= power(k + 1); };
  // The highest peak of all: the oscillation that would enter the noise's
  // residuals if coarsely sampled, and the one described when there is no rhythm.
  int kp = -1;
  for (int k = k_lo + 1; k < k_hi; ++k)
    if (local_max(k) && (kp < 0 || power(k) > power(kp))) kp = k;
  // The power noise of any colour has around bin k: the median over a ring
  // of frequencies, k/3…k/1.5 and 1.5k…3k, that leaves out the peak's own
  // spread (a breath rate wanders by tens of percent) but follows the
  // background's slope; as the mean of an exponential variable (median / ln 2).
  auto noise_power = [&](int k) {
    std::vector<double> p;
    for (int j = std::max(k_lo, k / 3); j <= std::min(k_hi, static_cast<int>(k / 1.5)); ++j)
      p.push_back(power(j));
    for (int j = std::max(k_lo, static_cast<int>(k * 1.5)); j <= std::min(k_hi, 3 * k); ++j)
      p.push_back(power(j));
    if (p.size() < 16)  // a ring cut away by the band's ends: the whole neighbourhood
      for (int j = std::max(k_lo, k / 2); j <= std::min(k_hi, 2 * k); ++j) p.push_back(power(j));
    return detail::median(p) / std::log(2.0);
  };
  // The power a sample-to-sample noise has at bin k: white of its σ, or
  // correlated (AR(1)), more at low rates (at least a trace, so that a
  // noise-free curve still divides).
  auto floor_of = [&](const SampleNoise& noise, int k) {
    return std::max(
        noise.sigma * noise.sigma * w2sum * noise.relative_density(2 * M_PI * k * df * u.dt),
        1e-24);
  };
  // The breath's lines: the power above the noise's own (first measured
  // without them, so white or correlated) within ±25 % of the highest peak
  // and of its 2nd and 3rd harmonics (the spread of a rate that wanders),
  // each as one line at its power's centroid, of that variance (Parseval: a
  // one-sided bin holds 2 |X|² / (nfft Σw²)). Summed over the window, the
  // noise's own ordinates add nothing on average, and only an excess beyond
  // 3 SD of their sum (exponential, each independent one's SD its mean) is
  // a line: on correlated noise alone the highest peak is the noise's.
  std::vector<SpectralLine> lines;
  const double per_resolution = static_cast<double>(nfft) / n;  // padded bins per 1 / span
  if (kp > 0) {
    const SampleNoise first = sample_noise(curve);
    const int top = static_cast<int>(X.size()) / 2 - 1;
    std::vector<char> taken(X.size() / 2, 0);
    for (int h = 1; h <= 3 && h * kp < top; ++h) {
      double excess = 0, positive = 0, fsum = 0, floor_sum = 0;
      int bins = 0;
      for (int k = std::max(1, static_cast<int>(h * kp / 1.25));
           k <= std::min(top, static_cast<int>(h * kp * 1.25)); ++k) {
        if (taken[k]) continue;
        taken[k] = 1;
        ++bins;
        const double floor = floor_of(first, k);
        floor_sum += floor;
        excess += power(k) - floor;
        positive += std::max(0.0, power(k) - floor);
        fsum += std::max(0.0, power(k) - floor) * k * df;
      }
      const double noise_sd =
          bins > 0 ? floor_sum / bins * per_resolution * std::sqrt(bins / per_resolution) : 0;
      if (excess < 3 * noise_sd) excess = 0;
      if (h == 1 || (excess > 0 && positive > 0))  // the fundamental first, always
        lines.push_back(
            {positive > 0 ? fsum / positive : kp * df, std::max(0.0, 2 * excess / (nfft * w2sum))});
    }
  }
  // The curve's sample-to-sample noise, its breath taken out, and its power at bin k.
  r.noise = sample_noise(curve, lines);
  const double white = std::max(r.noise.sigma * r.noise.sigma * w2sum, 1e-24);
  auto sensor_floor = [&](int k) { return floor_of(r.noise, k); };
  // The power noise has at bin k as white plus a power law (posture drift,
  // sway), fitted to the whole periodogram with its peaks trimmed out
  // (detail/noise_background.h): its ordinates over it are exponential
  // whatever the noise's colour. Against it a sub-harmonic or a rival
  // rhythm must stand out of the drift, not only of the white floor.
  std::vector<double> pw(nfft / 2 + 1);
  for (size_t k = 0; k < pw.size(); ++k) pw[k] = std::norm(X[k]);
  detail::NoiseBackgroundOptions bo;
  bo.trim_halfwidth = static_cast<int>(std::ceil(2 * per_resolution));
  // The white part has the sensor noise's shape: a correlated noise's
  // excess at low rates is the sensor's, not drift.
  std::function<double(double)> shape;
  if (r.noise.rho > 0)
    shape = [noise = r.noise, dt = u.dt](double f) {
      return noise.relative_density(2 * M_PI * f * dt);
    };
  const detail::NoiseBackground background = detail::fit_noise_background(
      pw, df, std::max(static_cast<int>(std::ceil(2 * per_resolution)), k_lo / 2), k_hi, bo, shape);
  r.background_alpha = background.alpha;
  r.background_white = background.white / std::max(white, 1e-300);
  auto coloured = [&](int k) { return std::max({background(k * df), sensor_floor(k), 1e-24}); };
  const double independent = (f_hi - f_lo) * span;  // independent frequencies searched
  // Over all independent rates, for a statistic whose tail at z is e^−z · tail.
  auto false_alarm_1 = [&](double z, double tail) {
    return -std::expm1(independent * std::log1p(-std::min(1.0, std::exp(-z) * tail)));
  };
  // The chance that noise alone gives a peak at some rate as strong as the
  // one at bin k, its power over `floor` (per bin) summed over its first K
  // harmonics (K = 1…3, the most significant; a non-sinusoidal breath puts
  // part of its power there). A sum of K exponential ordinates is Gamma(K):
  // tail e^−z Σ_{i<K} zⁱ/i!. Three K tried: × 3.
  auto harmonic_false_alarm = [&](int k, const std::function<double(int)>& floor,
                                  int max_harmonics = 3) {
    double z = 0, best = 1;
    for (int K = 1; K <= max_harmonics && K * k <= k_hi; ++K) {
      const int c = K * k;  // the harmonic's bin, or its neighbour's where that is higher
      const int j = K == 1 ? c : std::max({c - 1, c, std::min(c + 1, k_hi)}, [&](int a, int b) {
        return power(a) < power(b);
      });
      z += power(j) / floor(j);
      double tail = 0, term = 1;
      for (int i = 0; i < K; ++i) tail += term, term *= z / (i + 1);
      best = std::min(best, std::min(1.0, 3 * false_alarm_1(z, tail)));
    }
    return best;
  };
  // A rhythm: a local maximum significant against the curve's own
  // sample-to-sample noise (white, or correlated where it is)
  // that stands out of the power around it (min_peak_contrast). A large
  // transient (the patient moving) puts much power into the band, but smoothly.
  // (Not also against the fitted background: docs/breath.md, "Posture drift
  // alone", tried and not kept.)
  // (max_harmonics: as harmonic_false_alarm's; 1 judges the peak's own power alone.)
  auto is_rhythm = [&](int k, int max_harmonics = 3) {
    return harmonic_false_alarm(k, sensor_floor, max_harmonics) <= o.max_false_alarm &&
           power(k) >= o.min_peak_contrast * noise_power(k);
  };
  // The strongest rhythm within bins [a, b], or −1.
  auto strongest_rhythm = [&](int a, int b) {
    int best = -1;
    for (int k = std::max(a, k_lo + 1); k <= std::min(b, k_hi - 1); ++k)
      if (local_max(k) && (best < 0 || power(k) > power(best)) && is_rhythm(k)) best = k;
    return best;
  };
  if (kp < 0) {
    r.note = "no spectral peak in the breathing band";
    return r;
  }
  r.peak_bpm = 60 * kp * df;
  r.significance = power(kp) / sensor_floor(kp);
  r.false_alarm = harmonic_false_alarm(kp, sensor_floor);
  r.contrast = power(kp) / noise_power(kp);
  r.coloured_false_alarm = harmonic_false_alarm(kp, coloured);
  const int kr = strongest_rhythm(k_lo, k_hi);
  if (kr < 0) {
    r.note = fmt("no clear breathing rhythm: the strongest rate (%.1f /min) could be noise "
                 "(false-alarm chance %.2g",
                 r.peak_bpm, r.false_alarm) +
             fmt(" against white noise, %.2g against the curve's own noise colour",
                 r.coloured_false_alarm) +
             fmt(", %.1f × the power around it)", r.contrast);
    return r;
  }
  kp = kr;
  // Is the peak a harmonic of the true rate? A rhythm at f/2 or f/3 with a
  // fair share of f's power is the fundamental of a non-sinusoidal breath.
  const int half_width = std::max(1, static_cast<int>(std::lround(1.5 / (span * df))));
  // The evidence for a fundamental at bin ks below the peak at k·ks that the
  // peak cannot explain: its harmonics that are not the peak's (j·ks, j not a
  // multiple of k), their power over the coloured background summed
  // (Gamma(J) tail), over the few independent rates of the sub-harmonic's
  // window. A movement can lift the band's low end so that the fundamental
  // itself barely stands out, while its odd harmonics still do; posture
  // drift has none.
  auto foreign_harmonics_false_alarm = [&](int ks, int k) {
    double z = 0;
    int J = 0;
    for (int j = 1; j * ks <= k_hi; ++j) {
      if (j % k == 0) continue;
      const int c = j * ks;
      const int b = j == 1 ? c : std::max({c - 1, c, std::min(c + 1, k_hi)}, [&](int a, int b) {
        return power(a) < power(b);
      });
      z += power(b) / coloured(b);
      ++J;
    }
    double tail = 0, term = 1;
    for (int i = 0; i < J; ++i) tail += term, term *= z / (i + 1);
    const double trials = std::max(1.0, 2 * half_width / per_resolution);
    return std::min(1.0, trials * std::exp(-z) * tail);
  };
  for (int k : {2, 3}) {
    const int c = static_cast<int>(std::lround(static_cast<double>(kp) / k));
    const int ks = strongest_rhythm(c - half_width, c + half_width);
    // As significant as the peak itself must be, against the power around it
    // too: halving a true rate is the worst mistake a breath analyser can make.
    if (ks < 0 || power(ks) < o.subharmonic_power_share * power(kp) ||
        !(harmonic_false_alarm(ks, coloured, 1) <= o.max_false_alarm ||
          foreign_harmonics_false_alarm(ks, k) <= o.max_false_alarm))
      continue;
    r.note = fmt("the strongest spectral peak (%.1f /min) is a harmonic: the rate is %.1f /min",
                 60 * kp * df, 60 * ks * df);
    kp = ks;
    break;
  }
  // Any sign of a fundamental below the rate, however weak: a peak out of
  // the power around it (the white floor alone would take a slow drift's
  // power there for one); and the strongest such peak that is a rhythm
  // against the sensor's noise, as a share of the rate's power.
  for (int k : {2, 3}) {
    const int c = static_cast<int>(std::lround(static_cast<double>(kp) / k));
    for (int j = std::max(c - half_width, k_lo + 1); j <= std::min(c + half_width, k_hi - 1); ++j)
      if (local_max(j)) {
        r.subharmonic_false_alarm =
            std::min(r.subharmonic_false_alarm, harmonic_false_alarm(j, coloured, 1));
        if (is_rhythm(j, 1) && power(j) / power(kp) > r.subharmonic_share)
          r.subharmonic_share = power(j) / power(kp), r.subharmonic_bpm = 60 * j * df;
      }
  }
  // The rate: the centroid of the peak's power above the fitted noise
  // background (not the white floor: under drift the background's excess
  // falls towards the band's low end and would pull the centroid there),
  // within ±25 % of it. Over a recording whose breath periods vary it is the
  // mean instantaneous rate, which is what counting breaths measures (eq. 4);
  // on a steady rhythm it is the peak.
  double sw = 0, swf = 0;
  for (int k = static_cast<int>(kp / 1.25); k <= std::min(k_hi, static_cast<int>(kp * 1.25)); ++k) {
    const double w = std::max(0.0, power(k) - coloured(k));
    sw += w;
    swf += w * k;
  }
  r.rate_bpm = 60 * (sw > 0 ? swf / sw : kp) * df;
  r.significance = power(kp) / sensor_floor(kp);
  r.false_alarm = harmonic_false_alarm(kp, sensor_floor);
  r.contrast = power(kp) / noise_power(kp);
  r.coloured_false_alarm = harmonic_false_alarm(kp, coloured);
  r.robust = r.false_alarm <= o.max_false_alarm_alone &&
             harmonic_false_alarm(kp, noise_power) <= o.max_false_alarm_alone;
  // Unambiguous too: no other rhythm (away from this one's spread and its
  // harmonics) holds half its power or more. Noise on a wandering rate can
  // lift a harmonic or a stray peak above a diluted fundamental.
  for (int k = k_lo + 1; k < k_hi && r.robust; ++k) {
    if (!local_max(k) || power(k) < 0.5 * power(kp) || (k > kp / 1.25 && k < kp * 1.25)) continue;
    bool harmonic = false;
    for (int j = 2; j <= 3; ++j) harmonic = harmonic || std::abs(k - j * kp) <= 0.05 * j * kp;
    // A rival must stand out of the drift too: posture drift lifts the
    // lowest rates of the band well above the white floor.
    if (harmonic || !is_rhythm(k) || !(harmonic_false_alarm(k, coloured, 1) <= o.max_false_alarm))
      continue;
    r.robust = false;
    r.note = fmt("another rhythm, at %.1f /min, is nearly as strong as the rate's (%.1f /min)",
                 60 * k * df, *r.rate_bpm);
  }
  r.amplitude = 2 * 2 * std::abs(X[kp]) / wsum;
  return r;
}

}  // namespace breathcam
