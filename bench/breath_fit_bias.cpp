// The Vt and IT bias of the breath analysis against the per-sample noise, by
// breathing pattern: the whole-breath fit and the local extremum fits alone
// (issue 12; docs/breath.md). Not a Google Benchmark: an accuracy report.
//
//   ./build/bench/breath_fit_bias [--seeds N] [--fps F ...] [--snr S ...] [--pattern TEXT]
//                                 [--given-flow] [--no-gate] [--ar1 RHO]
//
// Each run: 60 s of one pattern (sim::BreathingCurve) on a 1000 mL baseline,
// sampled at F Hz from a random phase, white Gaussian noise σ = true mean Vt ÷
// S; analyse_breaths() with default options, with the fit's bias not taken
// off (BreathFitOptions::bias_draws 0), and with the fit off
// (`--no-breath-fit`). --given-flow: each pattern's flow profile given, as a
// user who knows it gives it (constant, decelerating, sinusoidal); --no-gate:
// Vt reported however small against the noise (BreathOptions::min_snr 0);
// --ar1: the noise first-order autoregressive, lag-1 correlation RHO between
// samples (a depth camera's temporal filter), its marginal σ still Vt ÷ S.
// Truth: the mean Vt and IT of the breaths wholly inside [0.5, 59.5] s.
// Printed per pattern, rate and SNR: runs that gave Vt and IT, their mean
// error (the bias, %, s), their mean |Vt error| (%), the SD of the run's IT
// error between runs, the mean analysis time, and how many of them were
// warned that the curve does not settle the inspiratory flow.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "breath/breath_analysis.h"
#include "sim/breathing.h"

using namespace breathcam;

namespace {

struct Pattern {
  const char* name;
  bool ventilated;
  double vt_ml, rr_bpm, it_s, tau_s, insp_tau_s, pause_s;
};

const std::vector<Pattern>& patterns() {
  static const std::vector<Pattern> p = {
      {"volume control 500 mL 20/min", true, 500, 20, 0.9, 0.4, 0, 0},
      {"volume control 10 mL 50/min", true, 10, 50, 0.5, 0.15, 0, 0},
      {"pressure control 450 mL 15/min", true, 450, 15, 1.0, 0.5, 0.25, 0},
      {"volume control + 0.3 s pause", true, 400, 15, 1.0, 0.5, 0, 0.3},
      {"spontaneous 400 mL 15/min", false, 400, 15, 1.4, 0.6, 0, 0},
      {"spontaneous infant (defaults)", false, 0, 0, 0, 0, 0, 0},
  };
  return p;
}

sim::BreathingCurve make_curve(const Pattern& p, uint64_t seed) {
  if (p.ventilated) {
    sim::VentilatorSettings v;
    v.vt_ml = p.vt_ml, v.rr_bpm = p.rr_bpm, v.it_s = p.it_s, v.tau_s = p.tau_s;
    v.insp_tau_s = p.insp_tau_s, v.pause_s = p.pause_s;
    std::mt19937_64 rng(seed);
    const double phase = std::uniform_real_distribution<double>(0, 60 / p.rr_bpm)(rng);
    return sim::BreathingCurve::ventilator(v, 60, phase);
  }
  sim::SpontaneousSettings s;
  if (p.vt_ml > 0) s.vt_ml = p.vt_ml, s.rr_bpm = p.rr_bpm, s.it_s = p.it_s, s.tau_s = p.tau_s;
  return sim::BreathingCurve::spontaneous(s, 60, seed);
}

struct Tally {
  int runs = 0;
  int unsettled = 0;  // runs whose report says the curve does not settle the inspiratory flow
  double vt_err = 0, vt_abs = 0, it_err = 0, it_err2 = 0, seconds = 0;
};

}  // namespace

int main(int argc, char** argv) {
  int seeds = 10;
  std::string only;  // --pattern: the patterns whose name holds this
  std::vector<double> fps, snr;
  bool given_flow = false, gate = true;
  double rho = 0;  // --ar1
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool more = i + 1 < argc;
    if (a == "--seeds" && more) {
      seeds = std::atoi(argv[++i]);
    } else if (a == "--given-flow") {
      given_flow = true;
    } else if (a == "--no-gate") {
      gate = false;
    } else if (a == "--ar1" && more) {
      rho = std::atof(argv[++i]);
    } else if (a == "--pattern" && more) {
      only = argv[++i];
    } else if ((a == "--fps" || a == "--snr") && more) {
      auto& list = a == "--fps" ? fps : snr;
      while (i + 1 < argc && argv[i + 1][0] != '-') list.push_back(std::atof(argv[++i]));
    } else {
      std::fprintf(
          stderr,
          "usage: breath_fit_bias [--seeds N] [--fps F ...] [--snr S ...] [--pattern TEXT] "
          "[--given-flow] [--no-gate] [--ar1 RHO]\n");
      return 2;
    }
  }
  if (fps.empty()) fps = {15};
  if (snr.empty()) snr = {4, 6, 10};
  std::printf(
      "pattern | fps | SNR | runs: Vt bias / mean |Vt error| / IT bias ± SD between runs / s a "
      "run / runs warned that the curve does not settle the flow, whole-breath fit | the same, "
      "its bias not taken off | local fits only\n");
  for (const Pattern& p : patterns())
    if (std::string(p.name).find(only) != std::string::npos)
      for (double f : fps)
        for (double s : snr) {
          Tally t[3];
          for (int seed = 0; seed < seeds; ++seed) {
            const sim::BreathingCurve c = make_curve(p, 100 + seed);
            double vt = 0, it = 0;
            int n = 0;
            for (const sim::Breath& b : c.breaths())
              if (b.t_start_s > 0.5 && b.t_end_s() < 59.5) vt += b.vt_ml, it += b.ti_s, ++n;
            if (n == 0) continue;
            vt /= n, it /= n;
            std::mt19937_64 rng(7919ull * seed + 13);
            std::normal_distribution<double> gauss(0, vt / s);
            std::vector<VolumeSample> curve;
            // The phase drawn first, then the noise (with ρ 0, the draws of
            // the bench before --ar1); AR(1) stationary from the first sample.
            const double phase = std::uniform_real_distribution<double>(0, 1 / f)(rng);
            double noise = gauss(rng);
            for (double time = phase; time < 60; time += 1 / f) {
              curve.push_back({time, 1000 + c.volume_ml(time) + noise});
              noise = rho * noise + std::sqrt(1 - rho * rho) * gauss(rng);
            }
            for (int k = 0; k < 3; ++k) {
              BreathOptions o;
              o.fit.enabled = k < 2;
              if (k == 1) o.fit.bias_draws = 0;
              if (!gate) o.min_snr = 0;
              if (given_flow)
                o.fit.flow = !p.ventilated      ? FlowProfile::Sinusoidal
                             : p.insp_tau_s > 0 ? FlowProfile::Decelerating
                                                : FlowProfile::Constant;
              const auto start = std::chrono::steady_clock::now();
              const BreathSummary r = analyse_breaths(curve, o);
              t[k].seconds +=
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
              if (!r.vt_ml || !r.it_s) continue;
              t[k].unsettled += r.flow_unsettled;
              const double e = 100 * (*r.vt_ml / vt - 1);
              t[k].vt_err += e, t[k].vt_abs += std::abs(e), t[k].it_err += *r.it_s - it;
              t[k].it_err2 += (*r.it_s - it) * (*r.it_s - it);
              ++t[k].runs;
            }
          }
          std::printf("%s | %g | %g |", p.name, f, s);
          for (const Tally& x : t) {
            const double n = std::max(1, x.runs);
            const double it_sd =
                x.runs > 1
                    ? std::sqrt(std::max(0.0, (x.it_err2 - x.it_err * x.it_err / n) / (n - 1)))
                    : 0.0;
            std::printf(" %d runs: %+.2f %% / %.2f %% / %+.3f ± %.3f s / %.2f s / %d |", x.runs,
                        x.vt_err / n, x.vt_abs / n, x.it_err / n, it_sd, x.seconds / seeds,
                        x.unsettled);
          }
          std::printf("\n");
          std::fflush(stdout);
        }
}
