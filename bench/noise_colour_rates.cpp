// Not a Google Benchmark: the respiratory rate of paced breathing (10 and
// 15 /min, CV 3 %, 65 s at 15 fps, 10 mL breaths) in noise of several colours
// at one per-sample SNR (Vt ÷ the noise's own σ), against a plain periodogram's
// top peak. The held-out recordings' noise is not known to be white (issue 11):
// a stereo camera's error is correlated from frame to frame, and people sway.
// Per colour: rates within 1 /min of the truth (eq. 4 over the true breaths),
// wrong rates, nulls. --no-breathing keeps the noise only: every rate is wrong.
//
// The colours (σ the per-sample σ the SNR sets):
//   white             Gaussian, σ
//   white + OU drift  0.8σ white + Ornstein–Uhlenbeck drift of SD 2σ, τ 15 s
//   pink + white      0.7σ white + 0.7σ of six AR(1)s an octave apart (≈ 1/f)
//   random walk       0.9σ white + a random walk of 0.05σ a sample
//   sway 3 /min       0.9σ white + a 3 /min sine of amplitude 0.6σ
//   quantised         σ white, the curve rounded to whole σ
//   AR(1) 0.7         each sample 0.7 × the last + white: σ in all, correlated
//                     over 3 samples (0.2 s), as a depth filter's or a fixed
//                     speckle pattern's error is
//
// usage: noise_colour_rates [--snr 1] [--seeds N] [--no-breathing] [--colour K] [--verbose]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "breath/breath_analysis.h"
#include "plain_periodogram.h"
#include "sim/breathing.h"

using namespace breathcam;

namespace {

const char* const kColours[] = {"white",       "white + OU drift", "pink + white", "random walk",
                                "sway 3 /min", "quantised",        "AR(1) 0.7"};
constexpr int kNumColours = 7;

// One noisy curve of colour `colour` about 1000 + truth(t), σ per sample.
std::vector<VolumeSample> noisy_curve(const sim::BreathingCurve& c, int colour, double sigma,
                                      uint64_t seed) {
  std::mt19937_64 rng(seed * 7 + 1);
  std::normal_distribution<double> g(0, 1);
  const double dt = 1 / 15.0;
  double drift = 0, walk = 0, ar = 0, pink[6] = {0};
  const double sway_phase = 2 * M_PI * std::uniform_real_distribution<double>(0, 1)(rng);
  std::vector<VolumeSample> curve;
  for (int i = 0; i * dt < 65; ++i) {
    const double t = i * dt;
    double e = 0;
    switch (colour) {
      case 0:
      case 5:
        e = sigma * g(rng);
        break;
      case 1:
        drift += -drift * dt / 15 + std::sqrt(2 * dt / 15) * 2 * sigma * g(rng);
        e = 0.8 * sigma * g(rng) + drift;
        break;
      case 2: {
        double p = 0;
        for (int k = 0; k < 6; ++k) {
          const double a = std::exp(-dt * std::pow(4.0, k) / 20);
          pink[k] = a * pink[k] + std::sqrt(1 - a * a) * g(rng);
          p += pink[k] / std::sqrt(6.0);
        }
        e = 0.7 * sigma * g(rng) + 0.7 * sigma * p;
        break;
      }
      case 3:
        walk += 0.05 * sigma * g(rng);
        e = 0.9 * sigma * g(rng) + walk;
        break;
      case 4:
        e = 0.9 * sigma * g(rng) + 0.6 * sigma * std::sin(2 * M_PI * 3 / 60 * t + sway_phase);
        break;
      case 6:
        ar = 0.7 * ar + std::sqrt(1 - 0.49) * sigma * g(rng);
        e = ar;
        break;
    }
    double v = 1000 + c.volume_ml(t) + e;
    if (colour == 5) v = sigma * std::round(v / sigma);
    curve.push_back({t, v});
  }
  return curve;
}

}  // namespace

int main(int argc, char** argv) {
  double snr = 1;
  int seeds = 20;
  bool breathing = true, verbose = false;
  int only = -1;  // --colour K: that colour alone (0…6, in the table's order)
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--snr" && i + 1 < argc) {
      snr = std::atof(argv[++i]);
    } else if (a == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (a == "--no-breathing") {
      breathing = false;
    } else if (a == "--verbose") {
      verbose = true;
    } else if (a == "--colour" && i + 1 < argc) {
      only = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: noise_colour_rates [--snr 1] [--seeds N] [--no-breathing] "
                   "[--colour K] [--verbose]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  if (!(snr > 0) || seeds < 1 || only >= kNumColours) {
    std::fprintf(stderr, "noise_colour_rates: --snr must be > 0, --seeds ≥ 1 and --colour < %d\n",
                 kNumColours);
    return 2;
  }
  const double vt = 10;
  std::printf(
      "Paced breathing, 10 and 15 /min × %d seeds, 65 s at 15 fps, per-sample SNR %.2f%s.\n\n",
      seeds, snr, breathing ? "" : ", no breathing: every rate given is wrong");
  std::printf("| noise | right (±1 /min) | wrong | null | plain periodogram right |\n");
  std::printf("|---|---|---|---|---|\n");
  for (int colour = 0; colour < kNumColours; ++colour) {
    if (only >= 0 && colour != only) continue;
    int right = 0, wrong = 0, none = 0, plain = 0;
    for (double rr : {10.0, 15.0})
      for (int s = 0; s < seeds; ++s) {
        const uint64_t seed = 50000 + 1000 * colour + 100 * (rr == 15) + s;
        sim::SpontaneousSettings st;
        st.rr_bpm = rr, st.rr_cv = 0.03, st.vt_ml = breathing ? vt : 1e-6, st.vt_cv = 0.05;
        st.it_s = 0.4 * 60 / rr, st.it_cv = 0.03, st.tau_s = 60 / rr / 6;
        const auto c = sim::BreathingCurve::spontaneous(st, 66, seed);
        const std::vector<VolumeSample> curve = noisy_curve(c, colour, vt / snr, seed);
        const double truth = sim::true_rate_bpm(c.breaths(), 0, 65);  // eq. 4
        const BreathSummary r = analyse_breaths(curve);
        const bool ok = r.rr_bpm && breathing && std::abs(*r.rr_bpm - truth) <= 1;
        if (!r.rr_bpm)
          ++none;
        else if (ok)
          ++right;
        else
          ++wrong;
        plain += breathing && std::abs(bench::plain_periodogram_bpm(curve) - truth) <= 1;
        if (verbose && !ok) {
          const RateEstimate& e = r.spectral;
          std::fprintf(
              stderr,
              "%s seed %llu truth %.2f: rr %s (%s), quality %.2f, detection SNR %.1f; "
              "spectral %s (peak %.1f, fa %.2g, coloured %.2g, robust %d), noise rho %.2f\n",
              kColours[colour], static_cast<unsigned long long>(seed), truth,
              r.rr_bpm ? std::to_string(*r.rr_bpm).c_str() : "null", r.rr_source.c_str(), r.quality,
              r.detection_snr, e.rate_bpm ? std::to_string(*e.rate_bpm).c_str() : "null",
              e.peak_bpm, e.false_alarm, e.coloured_false_alarm, e.robust ? 1 : 0, e.noise.rho);
        }
      }
    std::printf("| %s | %d | %d | %d | %s |\n", kColours[colour], right, wrong, none,
                breathing ? std::to_string(plain).c_str() : "–");
    std::fflush(stdout);
  }
  return 0;
}
