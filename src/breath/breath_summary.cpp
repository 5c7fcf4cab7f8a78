#include <cmath>

#include "breath/detail/format.h"
#include "breath/detail/summary.h"
#include "io/detail/median.h"

namespace breathcam::detail {

namespace {

// SD by the paper's equations 5, 8, 10: population SD (divided by N).
double population_sd(const std::vector<double>& x, double mean) {
  double s = 0;
  for (double v : x) s += (v - mean) * (v - mean);
  return std::sqrt(s / x.size());
}

double mean_of(const std::vector<double>& x) {
  double m = 0;
  for (double v : x) m += v / x.size();
  return m;
}

}  // namespace

void summarise(BreathSummary& r, const std::vector<double>& swing, double smoothed_sigma,
               double t_first, double t_last, const BreathOptions& o) {
  const size_t n = r.breaths.size();
  // How clearly the breaths stand out of the noise where they were found.
  r.detection_snr = n == 0 ? 0 : smoothed_sigma > 0 ? median(swing) / smoothed_sigma : 1e9;
  // (At least four breaths, for this and for agreeing with the rhythm, on a
  // curve long enough to hold four at the slowest rate: one or two big swings
  // may be a movement, or the smoothing's own making.)
  const std::optional<double> spectral = r.spectral.rate_bpm;
  const bool short_curve =
      t_last - t_first < 3 * 60 / o.rate.min_bpm;  // too short for 4 slow breaths
  bool clear = r.detection_snr >= o.clear_breath_snr && (n >= 4 || (short_curve && n > 0));

  // Eq. 4–6: distances between consecutive peaks.
  std::vector<double> d;     // between adjacent breaths: none across a motion artefact
  std::vector<size_t> d_at;  // the breath each interval starts at
  for (size_t k = 1; k < n; ++k) {
    const double a = r.breaths[k - 1].t_peak_s, b = r.breaths[k].t_peak_s;
    bool across = false;
    for (double t : r.artefacts_s) across = across || (t > a && t < b);
    if (across) continue;
    d.push_back(b - a);
    d_at.push_back(k - 1);
  }
  const double D = d.empty() ? 0 : mean_of(d);
  // The breath count against the rhythm: between the first and the last
  // peak, the spectral rate expects span × rate intervals; the breaths must
  // have that many, to within half a breath (or rate_agreement of them on
  // long recordings, where the rate itself varies).
  // And they account for the whole curve: no more than two periods from
  // either end to the nearest breath (a weak rhythm found in a part of the
  // curve only may be the smoothing's own making).
  const double expected = d.empty() || !spectral ? 0 : D * d.size() * *spectral / 60;
  auto covered_at = [&](double bpm) {
    return n > 0 && r.breaths.front().t_peak_s - t_first <= 2 * 60 / bpm &&
           t_last - r.breaths.back().t_peak_s <= 2 * 60 / bpm;
  };
  const bool covered = spectral && covered_at(*spectral);
  auto count_matches = [&](double want) {
    return std::abs(static_cast<double>(d.size()) - want) <= std::max(0.5, o.rate_agreement * want);
  };
  bool agree = d.size() >= 3 && spectral && covered && count_matches(expected);
  // Clear breaths at a half or a third of the rhythm: the spectrum's
  // strongest peak is their harmonic (a ventilator's flat-topped breath, a
  // movement's power lifting the band's low end). The breaths decide the
  // octave, which the spectrum alone cannot always.
  int harmonic_of_breaths = 0;
  for (int k = 2; k <= 3 && !agree && d.size() >= 3 && spectral; ++k)
    if (r.detection_snr >= o.clear_breath_snr && covered_at(*spectral / k) &&
        count_matches(expected / k))
      agree = true, harmonic_of_breaths = k;
  const double q = r.detection_snr * r.detection_snr;
  // A rhythm that does not stand out of the curve's own noise (its fitted
  // white + power-law spectrum) may be drift or sway that the breath
  // detection, judged against the white noise alone, takes for breaths.
  const bool drift_like =
      r.spectral.searched && r.spectral.coloured_false_alarm > o.max_coloured_false_alarm;
  auto drift_note = [&] {
    return fmt(
        "does not stand out of its own drift and noise (false-alarm chance %.2g against their "
        "fitted spectrum)",
        r.spectral.coloured_false_alarm);
  };
  // Halved without the rhythm's confirmation, unless the curve is too short
  // to have one, and halved again for a rhythm that may be drift.
  r.quality = (q / (q + o.quality_half_snr * o.quality_half_snr)) *
              (agree || !r.spectral.searched ? 1.0 : 0.5) * (drift_like ? 0.5 : 1.0);
  // Clear breaths far from a robust rhythm's count with no pause among them
  // were split (drift, a posture change) or merged: not trusted either.
  const double md = d.empty() ? 0 : median(d);
  bool pause = false;
  for (double x : d) pause = pause || x > 2.5 * md;
  const bool contradicted = !agree && spectral && r.spectral.robust && !d.empty() && !pause &&
                            std::abs(d.size() / expected - 1) > o.max_count_mismatch;
  if (contradicted) clear = false;
  // Clear breaths no nearer (by ratio) the rhythm's count than that of a
  // rhythm near its half or third holding a fair share of its power: the
  // strongest peak may be the breaths' harmonic as well as the breaths
  // merged. Halving or doubling the rate is the worst mistake there is, so
  // neither is reported.
  const bool octave_in_doubt =
      contradicted && r.spectral.subharmonic_share >= o.rate.subharmonic_power_share &&
      static_cast<double>(d.size()) <= expected * std::sqrt(r.spectral.subharmonic_bpm / *spectral);

  if (!agree && !clear) {
    // Breaths this weak are trusted only when their count matches the rhythm.
    const std::string found = n == 0 ? std::string("no breath found")
                                     : fmt("%.0f breaths found at %.1f σ of the smoothed noise",
                                           static_cast<double>(n), r.detection_snr);
    // The rhythm alone, when it is unambiguous and the breaths found with it
    // come near its count (a harmonic taken for the rate leaves far fewer).
    const double n_expected = (t_last - t_first) * (spectral ? *spectral : 0) / 60;
    const bool no_subharmonic = r.spectral.subharmonic_false_alarm >= o.spectrum_alone_subharmonic;
    const bool beyond_doubt =
        r.spectral.false_alarm <= o.spectrum_alone_false_alarm && no_subharmonic;
    const bool out_of_its_noise =
        r.spectral.coloured_false_alarm <= o.spectrum_alone_coloured_false_alarm && no_subharmonic;
    // Whatever it stands against the white floor, a rhythm alone must also
    // stand out of the curve's own noise, drift included.
    if (spectral && !drift_like && r.spectral.robust && !octave_in_doubt &&
        (n >= o.spectrum_min_breath_share * n_expected || beyond_doubt || out_of_its_noise)) {
      r.rr_bpm = *spectral;
      r.rr_source = "spectrum";
      if (contradicted) {
        r.warnings.push_back(
            fmt("%.0f breaths between the first and last peak where the curve's clear rhythm "
                "(%.1f /min) has ",
                static_cast<double>(d.size()), *spectral) +
            fmt("%.1f, and no pause: breaths split or merged (drift, posture), RR from the "
                "spectrum; Vt and times not reported",
                expected));
        return;
      }
      r.quality = std::min(r.quality, 0.5 * (1 - r.spectral.false_alarm) *
                                          (q / (q + o.quality_half_snr * o.quality_half_snr)));
      r.warnings.push_back(
          found + fmt(", too weak to tell from noise (noise %.2f mL rms a sample)", r.noise_ml) +
          fmt(": RR %.1f /min from the curve's spectrum; Vt and times not "
              "reported (the breaths are marked, unconfirmed)",
              *spectral));
      return;
    } else if (octave_in_doubt && !drift_like) {
      r.warnings.push_back(
          fmt("%.0f clear breaths between the first and last peak: no nearer the %.1f that the ",
              static_cast<double>(d.size()), expected) +
          fmt("curve's strongest rhythm (%.1f /min) expects ", *spectral) +
          fmt("than the %.1f of a rhythm at %.1f /min, ",
              expected * r.spectral.subharmonic_bpm / *spectral, r.spectral.subharmonic_bpm) +
          fmt("which holds %.0f %% of its power: the rate may be either, nothing reported",
              100 * r.spectral.subharmonic_share));
    } else if (contradicted && !drift_like) {
      r.warnings.push_back(
          fmt("%.0f clear breaths between the first and last peak where the curve's rhythm "
              "(%.1f /min) has ",
              static_cast<double>(d.size()), *spectral) +
          fmt("%.1f, and too few breaths found for that rhythm alone: nothing reported", expected));
    } else {
      r.warnings.push_back(
          "the curve does not clearly show breathing: " + found +
          fmt(" (noise %.2f mL rms a sample), ", r.noise_ml) +
          (!spectral    ? "and no significant rhythm: " + r.spectral.note
           : drift_like ? fmt("and a rhythm at %.1f /min that ", *spectral) + drift_note()
                        : fmt("and a rhythm at %.1f /min too faint to report alone", *spectral)));
    }
    r.breaths.clear();
    return;
  }
  if (n == 0) {
    r.warnings.push_back("no breath found: the curve is flat or only noise (noise " +
                         fmt("%.2f mL rms)", r.noise_ml));
    return;
  }
  if (harmonic_of_breaths > 0)
    r.warnings.push_back(fmt("the curve's strongest rhythm (%.1f /min) is ", *spectral) +
                         (harmonic_of_breaths == 2 ? "twice" : "three times") +
                         fmt(" the clear breaths' rate (%.1f /min): its harmonic", 60 / D));
  if (spectral && !d.empty() && !agree)
    r.warnings.push_back(
        fmt("the breaths' rate (%.1f /min) and the curve's rhythm (%.1f /min) "
            "disagree: irregular breathing, pauses or missed breaths",
            60 / D, *spectral));

  std::vector<double> vt, it, te;
  for (const auto& b : r.breaths) vt.push_back(b.vt_ml), it.push_back(b.it_s), te.push_back(b.te_s);
  const double vt_mean = mean_of(vt);
  if (vt_mean < o.min_snr * r.noise_ml) {
    r.warnings.push_back(
        fmt("Vt and times not reported: breaths of %.2f mL against %.2f mL rms noise a sample "
            "bias the extremum fits",
            vt_mean, r.noise_ml));
  } else {
    r.vt_ml = vt_mean;
    r.vt_sd_ml = population_sd(vt, vt_mean);
    r.it_s = mean_of(it);
    r.it_sd_s = population_sd(it, *r.it_s);
    r.te_s = mean_of(te);
    r.te_sd_s = population_sd(te, *r.te_s);
    if (*r.te_s > 0) r.ie_ratio = *r.it_s / *r.te_s;
  }

  if (d.empty()) {
    r.warnings.push_back(n < 2 ? "only one breath: no respiratory rate (it needs two peaks)"
                               : "no two adjacent breaths: no respiratory rate");
  } else {
    const double sd = population_sd(d, D);
    const double md = median(d);
    for (size_t k = 0; k < d.size(); ++k)
      if (d[k] > 2.5 * md)
        r.warnings.push_back(
            fmt("pause: %.1f s between breaths at t = %.1f s", d[k], r.breaths[d_at[k]].t_peak_s));
    if (sd / D > o.max_period_cv) {
      r.warnings.push_back(
          fmt("breathing too irregular for one rate: breath periods vary by "
              "%.0f %% (limit %.0f %%)",
              100 * sd / D, 100 * o.max_period_cv));
    } else {
      r.rr_bpm = 60 / D;
      r.rr_sd_bpm = 60 * sd / (D * D);
      r.rr_source = "breaths";
    }
  }
  if (r.vt_ml && r.rr_bpm) r.minute_volume_l_min = *r.vt_ml * *r.rr_bpm / 1000;
  if (drift_like)
    r.warnings.push_back(fmt("the curve's strongest rhythm (%.1f /min) ",
                             spectral ? *spectral : r.spectral.peak_bpm) +
                         drift_note() + ": the breaths may be drift or sway; quality halved");
  if (r.quality < 0.5)
    r.warnings.push_back(
        fmt("low quality %.2f: breaths at %.1f σ of the smoothed noise", r.quality,
            r.detection_snr) +
        (agree || !r.spectral.searched ? "" : ", not confirmed by the curve's rhythm"));
}

}  // namespace breathcam::detail
