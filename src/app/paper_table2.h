#pragma once
// Tables 1–2 of Rehouma et al. (the seed paper): each experiment's ventilator
// setting and the paper's own results (mean, SD over one minute), transcribed
// from shared/seed/paper-table2.csv. Published data, for side-by-side display.
#include <array>
#include <cmath>
#include <optional>
#include <string>

#include "io/types.h"

namespace breathcam::app {

struct PaperRow {
  int experiment;
  double vt_ml, rr_bpm, it_s;          // ventilator setting (Table 1)
  double paper_vt_ml, paper_vt_sd_ml;  // the paper's method (Table 2)
  double paper_rr_bpm, paper_rr_sd_bpm;
  double paper_it_s, paper_it_sd_s;
};

inline const std::array<PaperRow, 14>& paper_table2() {
  static const std::array<PaperRow, 14> rows = {{
      {1, 500, 20, 0.9, 498.64, 3.93, 19.1973, 1.09, 0.9493, 0.13},
      {2, 450, 20, 0.9, 453.36, 1.27, 19.8329, 0.87, 0.9454, 0.11},
      {3, 400, 20, 0.9, 401.47, 2.85, 18.9734, 1.03, 0.9756, 0.19},
      {4, 350, 20, 0.9, 348.53, 2.49, 19.3495, 0.34, 0.9463, 0.24},
      {5, 300, 20, 0.9, 298.91, 2.66, 20.4946, 0.94, 0.9317, 0.15},
      {6, 250, 20, 0.9, 250.09, 3.35, 19.9994, 0.25, 0.9983, 0.18},
      {7, 200, 30, 0.9, 200.37, 1.93, 29.3494, 0.97, 0.9195, 0.11},
      {8, 150, 30, 0.9, 149.63, 3.25, 29.2494, 0.96, 0.9156, 0.09},
      {9, 100, 30, 0.9, 101.37, 3.18, 29.4945, 1.02, 0.9865, 0.12},
      {10, 50, 40, 0.5, 48.63, 2.96, 39.9548, 0.94, 0.4851, 0.18},
      {11, 40, 40, 0.5, 44.37, 3.25, 39.3861, 1.01, 0.4946, 0.08},
      {12, 30, 40, 0.5, 27.63, 2.50, 39.3804, 0.88, 0.4995, 0.12},
      {13, 20, 40, 0.5, 21.05, 2.19, 39.6108, 0.67, 0.5008, 0.13},
      {14, 10, 50, 0.5, 7.95, 2.88, 49.4554, 0.79, 0.5204, 0.11},
  }};
  return rows;
}

/// The paper's row for a session named expNN whose reference is that
/// experiment's setting; std::nullopt otherwise.
inline std::optional<PaperRow> paper_row_for(const std::string& name, const Reference& ref) {
  if (name.size() < 4 || name.compare(0, 3, "exp") != 0) return std::nullopt;
  int n = 0;
  for (size_t k = 3; k < name.size(); ++k) {
    if (name[k] < '0' || name[k] > '9') return std::nullopt;
    n = 10 * n + (name[k] - '0');
  }
  for (const PaperRow& r : paper_table2())
    if (r.experiment == n && std::abs(r.vt_ml - ref.vt_ml) < 1e-6 &&
        std::abs(r.rr_bpm - ref.rr_bpm) < 1e-6 && std::abs(r.it_s - ref.it_s) < 1e-6)
      return r;
  return std::nullopt;
}

}  // namespace breathcam::app
