#include "breath/regional_breaths.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/Dense>

#include "breath/detail/mean_sd.h"
#include "io/error.h"

namespace breathcam {

namespace {

constexpr double kPi = 3.14159265358979323846;

// A quadratic fitted to (t, v) over the samples within ±half of t0 (at least
// the two nearest on either side), evaluated at t0: a breath's peak is curved,
// and a straight line over a window of a few samples (at 7 fps, ±1.5 samples
// is ±0.21 s of a 1.5 s breath) flattens it by how curved each region is
// there, which differs when the regions are out of phase.
double level_at(const std::vector<VolumeSample>& curve, const std::vector<double>& v, double t0,
                double half) {
  const auto by_time = [](const VolumeSample& s, double t) { return s.t_s < t; };
  const size_t mid = std::lower_bound(curve.begin(), curve.end(), t0, by_time) - curve.begin();
  size_t a = mid, b = mid;  // [a, b)
  while (a > 0 && (curve[a - 1].t_s >= t0 - half || mid - a < 2)) --a;
  while (b < curve.size() && (curve[b].t_s <= t0 + half || b - mid < 2)) ++b;
  const int n = static_cast<int>(b - a);
  if (n == 0) return 0;
  const int degree = std::min(2, n - 1);
  Eigen::MatrixXd X(n, degree + 1);
  Eigen::VectorXd y(n);
  for (int k = 0; k < n; ++k) {
    const double t = curve[a + k].t_s - t0;
    for (int d = 0; d <= degree; ++d) X(k, d) = std::pow(t, d);
    y[k] = v[a + k];
  }
  return X.colPivHouseholderQr().solve(y)[0];  // the value at t0
}

// The mean of angles on the circle, (−180°, 180°]; none without angles.
struct CircularMean {
  double cos_sum = 0, sin_sum = 0;
  void add(double deg) {
    cos_sum += std::cos(deg * kPi / 180);
    sin_sum += std::sin(deg * kPi / 180);
  }
  std::optional<double> deg() const {
    if (cos_sum == 0 && sin_sum == 0) return std::nullopt;
    return std::atan2(sin_sum, cos_sum) * 180 / kPi;
  }
};

}  // namespace

RegionalSummary analyse_regions(const std::vector<VolumeSample>& curve,
                                const RegionalCurves& regions, const BreathSummary& summary,
                                const RegionalOptions& o) {
  const std::vector<double>* cols[4] = {&regions.thorax_ml, &regions.abdomen_ml, &regions.left_ml,
                                        &regions.right_ml};
  const char* names[4] = {"thorax_ml", "abdomen_ml", "left_ml", "right_ml"};
  const bool sides = !regions.left_ml.empty() || !regions.right_ml.empty();
  const int n_cols = sides ? 4 : 2;
  for (int c = 0; c < n_cols; ++c)
    if (cols[c]->size() != curve.size())
      fail("regional curves", std::string(names[c]) + " has " + std::to_string(cols[c]->size()) +
                                  " values for " + std::to_string(curve.size()) + " samples");
  RegionalSummary out;
  out.breaths.resize(summary.breaths.size());
  if (curve.size() < 2) return out;
  const double dt = (curve.back().t_s - curve.front().t_s) / (curve.size() - 1);
  // Regional volume changes, the whole breath's definition at its instants.
  std::vector<double> thorax_share, left_share;
  for (size_t k = 0; k < summary.breaths.size(); ++k) {
    const BreathEvent& e = summary.breaths[k];
    const double half = std::max(1.5 * dt, o.level_window_cycles * (e.t_end_s - e.t_start_s));
    double change[4] = {0, 0, 0, 0};
    for (int c = 0; c < n_cols; ++c) {
      const double a = level_at(curve, *cols[c], e.t_start_s, half);
      const double p = level_at(curve, *cols[c], e.t_peak_s, half);
      const double z = level_at(curve, *cols[c], e.t_end_s, half);
      change[c] = 0.5 * ((p - a) + (p - z));
    }
    RegionalBreath& r = out.breaths[k];
    r.thorax_ml = change[0], r.abdomen_ml = change[1];
    const double ta = r.thorax_ml + r.abdomen_ml;
    if (ta > 0) thorax_share.push_back(100 * r.thorax_ml / ta);
    if (sides) {
      r.left_ml = change[2], r.right_ml = change[3];
      const double lr = change[2] + change[3];
      if (lr > 0) left_share.push_back(100 * change[2] / lr);
    }
  }
  // The phase angle of each breath (docs in thoraco_abdominal.h).
  std::vector<RegionalSample> samples(curve.size());
  for (size_t i = 0; i < curve.size(); ++i)
    samples[i] = {curve[i].t_s, regions.thorax_ml[i], regions.abdomen_ml[i]};
  std::vector<std::pair<double, double>> spans;
  for (const BreathEvent& e : summary.breaths)
    spans.emplace_back(spans.empty() ? e.t_start_s : std::max(e.t_start_s, spans.back().second),
                       e.t_end_s);
  std::vector<double> angles;
  CircularMean signed_mean;  // the breaths' signed angles on the circle
  if (!spans.empty()) {
    std::vector<BreathPhase> phases;
    try {
      phases = thoraco_abdominal_phase(samples, spans, o.phase);
    } catch (const std::invalid_argument& err) {
      out.warnings.push_back(std::string("no thoraco-abdominal phase: ") + err.what());
    }
    for (size_t k = 0; k < phases.size(); ++k) {
      RegionalBreath& r = out.breaths[k];
      r.taa_deg = phases[k].phase_deg;
      r.lissajous_deg = phases[k].lissajous_deg;
      r.relation = phases[k].relation;
      if (r.taa_deg) angles.push_back(*r.taa_deg);
      if (phases[k].signed_deg) signed_mean.add(*phases[k].signed_deg);
      if (r.relation == PhaseRelation::Synchronous) ++out.synchronous;
      if (r.relation == PhaseRelation::Asynchronous) ++out.asynchronous;
      if (r.relation == PhaseRelation::Paradoxical) ++out.paradoxical;
    }
  }
  // Each region's timing against the whole: the same phase measurement with
  // the whole curve in the thorax's place.
  std::optional<double> RegionalBreath::*const lag_of[4] = {
      &RegionalBreath::thorax_lag_deg, &RegionalBreath::abdomen_lag_deg,
      &RegionalBreath::left_lag_deg, &RegionalBreath::right_lag_deg};
  std::optional<double> RegionalSummary::*const mean_lag_of[4] = {
      &RegionalSummary::thorax_lag_deg, &RegionalSummary::abdomen_lag_deg,
      &RegionalSummary::left_lag_deg, &RegionalSummary::right_lag_deg};
  for (int c = 0; c < n_cols && !spans.empty(); ++c) {
    for (size_t i = 0; i < curve.size(); ++i)
      samples[i] = {curve[i].t_s, curve[i].volume_ml, (*cols[c])[i]};
    std::vector<BreathPhase> phases;
    try {
      phases = thoraco_abdominal_phase(samples, spans, o.phase);
    } catch (const std::invalid_argument&) {
      continue;  // said once, for the thoraco-abdominal phase above
    }
    CircularMean lag;
    for (size_t k = 0; k < phases.size(); ++k) {
      if (!phases[k].signed_deg) continue;
      out.breaths[k].*lag_of[c] = phases[k].signed_deg;
      lag.add(*phases[k].signed_deg);
    }
    out.*mean_lag_of[c] = lag.deg();
  }
  using detail::mean_sd;
  const detail::MeanSd ts = mean_sd(thorax_share), ls = mean_sd(left_share), an = mean_sd(angles);
  out.thorax_share_pct = ts.mean, out.thorax_share_sd_pct = ts.sd;
  out.left_share_pct = ls.mean, out.left_share_sd_pct = ls.sd;
  // The recording's angle: the breaths' signed angles averaged on the circle,
  // then folded (para01 at 7 fps: 174.5° as a mean of folded angles, for 180°).
  if (!angles.empty()) out.taa_deg = std::abs(signed_mean.deg().value_or(0));
  out.taa_sd_deg = an.sd;
  if (!summary.breaths.empty() && angles.empty())
    out.warnings.push_back("no breath's thoraco-abdominal phase could be measured");
  if (out.paradoxical > 0 && 2 * out.paradoxical >= static_cast<int>(angles.size()))
    out.warnings.push_back("paradoxical breathing: the abdomen moves against the thorax in " +
                           std::to_string(out.paradoxical) + " of " +
                           std::to_string(angles.size()) + " breaths");
  return out;
}

}  // namespace breathcam
