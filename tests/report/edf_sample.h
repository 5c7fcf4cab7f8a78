#pragma once
// The EDF+ export's test curve, shared by edf_export_test.cpp and the MNE
// check (write_edf_sample.cpp): a closed-form breath on camera timestamps.
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "report/edf_export.h"

namespace breathcam::test {

constexpr double kEdfPi = 3.14159265358979323846;
constexpr double kEdfPeriodS = 4, kEdfMeanMl = 2000, kEdfAmplitudeMl = 250;

/// The truth: V(t) = 2000 + 250 sin(2π t / 4) mL; troughs at 3 + 4k s, peaks at 1 + 4k s.
inline double edf_truth_ml(double t) {
  return kEdfMeanMl + kEdfAmplitudeMl * std::sin(2 * kEdfPi * t / kEdfPeriodS);
}

struct EdfSample {
  std::vector<VolumeSample> curve;
  BreathSummary breaths;
  std::vector<EdfAnnotation> alarms;
  EdfOptions options;
  double gap_start_s = 0, gap_end_s = 0;  ///< the samples either side of the gap
};

/// 30 fps from t = 0.0137 s to about 60.5 s, each timestamp jittered by up to
/// ±4 ms (mt19937, seed 16: the same on every machine), frames 100 and 101
/// dropped (no gap), and none from 30.0 to 31.0 s (a gap). Breaths at the
/// sine's troughs and peaks, a motion artefact, two alarms (one UTF-8).
inline EdfSample edf_sample() {
  EdfSample s;
  std::mt19937 rng(16);
  for (int i = 0; i < 1815; ++i) {
    const double jitter_s = (static_cast<double>(rng() % 8001) / 1000.0 - 4.0) / 1000.0;
    const double t = 0.0137 + i / 30.0 + jitter_s;
    if (i == 100 || i == 101 || (t > 30.0 && t < 31.0)) continue;
    s.curve.emplace_back(t, edf_truth_ml(t));
  }
  for (size_t i = 1; i < s.curve.size(); ++i)
    if (s.curve[i].t_s - s.curve[i - 1].t_s > 0.5) {
      s.gap_start_s = s.curve[i - 1].t_s;
      s.gap_end_s = s.curve[i].t_s;
    }
  for (double start = 3; start + 4 < s.curve.back().t_s; start += 4) {
    BreathEvent e;
    e.t_start_s = start;
    e.t_peak_s = start + 2;
    e.t_end_s = start + 4;
    e.insp_ml = e.exp_ml = e.vt_ml = 2 * kEdfAmplitudeMl;
    e.it_s = e.te_s = 2;
    s.breaths.breaths.push_back(e);
  }
  s.breaths.artefacts_s = {21.5};
  s.alarms = {{31.25, 10.0, "Apnoea alarm"},
              {45.125, std::nullopt, "Bewegung erkannt \u2013 \u00e4"}};
  s.options.patient_code = "P 07";
  s.options.recording = "sessions/exp07";
  s.options.start_utc = "2026-12-20T10:00:00.25Z";  // the first sample's
  return s;
}

}  // namespace breathcam::test
