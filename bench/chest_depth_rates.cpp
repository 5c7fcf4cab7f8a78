// Not a Google Benchmark: the respiratory rate on many D435-like chest-depth
// curves (sim/chest_depth.h), as the held-out recordings of issue 11 are: an
// adult paced at 10 and 15 /min, 65 s at 15 fps, at several distances. Per
// distance: rates within 1 /min of the truth (eq. 4 over the true breaths),
// wrong rates, nulls, and what a plain periodogram's top peak gives.
// --no-breathing keeps the noise and drift but not the breath (Vt 1 µL): every
// rate given is then wrong.
//
// --verbose prints each wrong or null curve's rate, spectrum and warnings.
//
// --invert analyses the raw depth (inspiration down), as a user who forgets `analyse --invert`.
// usage: chest_depth_rates [--seeds N] [--distances 1,2,2.5,3] [--no-breathing] [--invert]
//        [--verbose]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "breath/breath_analysis.h"
#include "plain_periodogram.h"
#include "sim/chest_depth.h"

using namespace breathcam;

using bench::plain_periodogram_bpm;

int main(int argc, char** argv) {
  int seeds = 20;
  std::vector<double> distances = {1, 2, 2.5, 3};
  bool breathing = true, verbose = false, invert = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (a == "--distances" && i + 1 < argc) {
      distances.clear();
      std::stringstream ss(argv[++i]);
      for (std::string d; std::getline(ss, d, ',');) distances.push_back(std::atof(d.c_str()));
    } else if (a == "--no-breathing") {
      breathing = false;
    } else if (a == "--verbose") {
      verbose = true;
    } else if (a == "--invert") {
      invert = true;
    } else {
      std::fprintf(stderr,
                   "usage: chest_depth_rates [--seeds N] [--distances 1,2,2.5,3] "
                   "[--no-breathing] [--invert] [--verbose]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  std::printf(
      "Chest-depth curves (sim::chest_depth_curve defaults), 10 and 15 /min × %d seeds "
      "per distance%s%s.\n\n",
      seeds, breathing ? "" : ", no breathing (Vt 1 µL): every rate given is wrong",
      invert ? ", sign inverted (raw depth)" : "");
  std::printf(
      "| distance | per-sample SNR | right (±1 /min) | wrong | null | plain periodogram right |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (double d : distances) {
    int right = 0, wrong = 0, none = 0, plain = 0;
    double snr = 0;
    for (double rr : {10.0, 15.0})
      for (int s = 0; s < seeds; ++s) {
        sim::ChestDepthOptions o;
        o.distance_m = d;
        o.rr_bpm = rr;
        if (!breathing) o.vt_ml = 1e-3;
        o.seed = static_cast<uint64_t>(7000 + 10 * s + (rr == 10 ? 1 : 2) + 1000 * d);
        sim::ChestDepthCurve r = sim::chest_depth_curve(o);
        if (invert)
          for (VolumeSample& v : r.curve) v.volume_ml = -v.volume_ml;
        const double truth = r.true_rate_bpm();
        const BreathSummary b = analyse_breaths(r.curve);
        snr += r.snr() / (2 * seeds);
        plain += breathing && std::abs(plain_periodogram_bpm(r.curve) - truth) <= 1;
        const bool ok = b.rr_bpm && breathing && std::abs(*b.rr_bpm - truth) <= 1;
        if (!b.rr_bpm)
          ++none;
        else if (ok)
          ++right;
        else
          ++wrong;
        if (verbose && !ok) {
          const RateEstimate& e = b.spectral;
          std::fprintf(
              stderr,
              "%g m seed %llu truth %.2f: rr %s (%s), quality %.2f, spectral %s "
              "(peak %.2f, fa %.2g, coloured %.2g, robust %d; background α %.1f, white %.2f)\n",
              d, static_cast<unsigned long long>(o.seed), truth,
              b.rr_bpm ? std::to_string(*b.rr_bpm).c_str() : "null", b.rr_source.c_str(), b.quality,
              e.rate_bpm ? std::to_string(*e.rate_bpm).c_str() : "null", e.peak_bpm, e.false_alarm,
              e.coloured_false_alarm, e.robust ? 1 : 0, e.background_alpha, e.background_white);
          for (const std::string& w : b.warnings) std::fprintf(stderr, "    %s\n", w.c_str());
        }
      }
    std::printf("| %g m | %.2f | %d | %d | %d | %s |\n", d, snr, right, wrong, none,
                breathing ? std::to_string(plain).c_str() : "–");
    std::fflush(stdout);
  }
  return 0;
}
