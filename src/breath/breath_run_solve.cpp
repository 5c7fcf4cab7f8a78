#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <limits>

#include "breath/detail/breath_fit_start.h"
#include "breath/detail/run_solve.h"

namespace breathcam::detail {

namespace {

// A sample's residual. Its segment is whichever of (k−1, k, k+1) holds t
// under the current onsets; k is where it started. Segments 0…m−1 are
// breaths, m the run's closing segment (the next inspiration's start). A
// sample formed from frames at several instants (VolumeSample::taps) is
// modelled as the same mixture of the model's values.
struct SampleResidual {
  int k, m;
  double t, v, sigma;
  std::vector<SampleTap> taps;
  template <typename T>
  bool operator()(const T* prev, const T* cur, const T* next, const T* shape, T* r) const {
    if (taps.empty()) {
      r[0] = (value(prev, cur, next, shape, T(t)) - T(v)) / T(sigma);
      return true;
    }
    // The weights as a mean's: a curve read from a file carries them
    // rounded (4 decimals in volume.csv), and on a curve 2 L above its zero a
    // sum off by 10⁻⁴ is 0.2 mL a sample, as large as an infant curve's noise.
    T sum(0);
    double weights = 0;
    for (const SampleTap& q : taps) {
      sum += T(static_cast<double>(q.weight)) *
             value(prev, cur, next, shape, T(t + static_cast<double>(q.dt_s)));
      weights += q.weight;
    }
    r[0] = (weights > 0 ? sum / T(weights) - T(v) : -T(v)) / T(sigma);
    return true;
  }
  template <typename T>
  T value(const T* prev, const T* cur, const T* next, const T* shape, const T& tt) const {
    if (tt < cur[kT0]) {
      if (k == 0) return before_run(cur, shape, tt);
      return breath_value(prev, shape, tt);
    }
    if (k == m) return after_run(prev, cur, shape, tt);
    if (tt >= next[kT0]) {
      if (k + 1 == m) return after_run(cur, next, shape, tt);
      return breath_value(next, shape, tt);
    }
    return breath_value(cur, shape, tt);
  }
};
// The same at the run's ends, where a neighbour is absent.
struct SampleFirst {  // k == 0: (cur, next)
  SampleResidual s;
  template <typename T>
  bool operator()(const T* cur, const T* next, const T* shape, T* r) const {
    return s(cur, cur, next, shape, r);
  }
};
struct SampleLast {  // k == m: (prev, cur)
  SampleResidual s;
  template <typename T>
  bool operator()(const T* prev, const T* cur, const T* shape, T* r) const {
    return s(prev, cur, cur, shape, r);
  }
};

// Continuity: breath k−1's expiration arrives at segment k's level at its onset.
struct Continuity {
  double weight;
  template <typename T>
  bool operator()(const T* prev, const T* cur, const T* shape, T* r) const {
    r[0] = (breath_value(prev, shape, cur[kT0]) - cur[kLevel]) * T(weight);
    return true;
  }
};

// A breath's log IT (or log τ) about the run's: the hierarchical prior.
struct Pooled {
  int slot;
  double weight;  // 1 / the prior's SD
  template <typename T>
  bool operator()(const T* breath, const T* run, T* r) const {
    r[0] = (breath[slot] - run[0]) * T(weight);
    return true;
  }
};

// The pause's prior: a half-normal about none.
struct NoPause {
  double weight;  // 1 / the prior's SD (a share of the inspiratory time)
  template <typename T>
  bool operator()(const T* shape, T* r) const {
    r[0] = shape[kPause] * T(weight);
    return true;
  }
};

// Sample s's residual (in units of sigma) in segment k of the run's model p,
// as the solve evaluates it (taps may reach the neighbours).
double residual_at(const VolumeSample& s, int k, const Params& p, const Shape& shape,
                   double sigma) {
  const int m = static_cast<int>(p.size()) - 1;
  const SampleResidual r{k, m, s.t_s, s.volume_ml, sigma, s.taps};
  double d = 0;
  r(p[std::max(k - 1, 0)].data(), p[k].data(), p[std::min(k + 1, m)].data(), shape.data(), &d);
  return d;
}

}  // namespace

double sum_squares_between(const std::vector<VolumeSample>& curve, const Params& p,
                           const Shape& shape, int k, int* count) {
  double ss = 0;
  int n = 0;
  const auto [first, end] = samples_within(curve, p[k][kT0], p[k + 1][kT0]);
  for (auto it = first; it != end; ++it) {
    if (it->t_s >= p[k + 1][kT0]) continue;
    const double d = residual_at(*it, k, p, shape, 1.0);
    ss += d * d;
    ++n;
  }
  *count = n;
  return ss;
}

std::vector<double> residuals_within(const std::vector<VolumeSample>& curve, double ta, double tb,
                                     double sigma, const Params& p, const Shape& shape) {
  const int m = static_cast<int>(p.size()) - 1;
  std::vector<double> out;
  const auto [first, end] = samples_within(curve, ta, tb);
  int k = 0;
  for (auto it = first; it != end; ++it) {
    while (k < m && it->t_s >= p[k + 1][kT0]) ++k;
    out.push_back(residual_at(*it, k, p, shape, sigma));
  }
  return out;
}

double solve_run(const std::vector<VolumeSample>& curve, double ta, double tb, double sigma,
                 Params& p, Shape& shape, const BreathFitOptions& o, bool pause, bool brake) {
  const int m = static_cast<int>(p.size()) - 1;
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (int k = 0; k <= m; ++k) problem.AddParameterBlock(p[k].data(), kSlots);
  problem.AddParameterBlock(shape.data(), kShapeSlots);
  // Each sample starts in the segment its time falls in.
  int k = 0;
  const auto [first, end] = samples_within(curve, ta, tb);
  for (auto it = first; it != end; ++it) {
    const VolumeSample& s = *it;
    while (k < m && s.t_s >= p[k + 1][kT0]) ++k;
    const SampleResidual r{k, m, s.t_s, s.volume_ml, sigma, s.taps};
    if (k == 0)
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<SampleFirst, 1, kSlots, kSlots, kShapeSlots>(
              new SampleFirst{r}),
          nullptr, p[0].data(), p[1].data(), shape.data());
    else if (k == m)
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<SampleLast, 1, kSlots, kSlots, kShapeSlots>(
              new SampleLast{r}),
          nullptr, p[m - 1].data(), p[m].data(), shape.data());
    else
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<SampleResidual, 1, kSlots, kSlots, kSlots, kShapeSlots>(
              new SampleResidual{r}),
          nullptr, p[k - 1].data(), p[k].data(), p[k + 1].data(), shape.data());
  }
  for (int j = 1; j <= m; ++j)
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<Continuity, 1, kSlots, kSlots, kShapeSlots>(
            new Continuity{1 / o.continuity_sigma}),
        nullptr, p[j - 1].data(), p[j].data(), shape.data());
  // The run's typical log IT and log τ, started at the breaths' means.
  std::array<double, 2> run{0, 0};
  for (int j = 0; j < m; ++j) run[0] += p[j][kLogTi] / m, run[1] += p[j][kLogTau] / m;
  const std::array<std::pair<int, double>, 2> pooled = {
      {{kLogTi, o.ti_spread}, {kLogTau, o.tau_spread}}};
  for (int q = 0; q < 2; ++q) {
    if (!(pooled[q].second > 0) || m < 2) continue;
    problem.AddParameterBlock(&run[q], 1);
    for (int j = 0; j < m; ++j)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Pooled, 1, kSlots, 1>(
                                   new Pooled{pooled[q].first, 1 / pooled[q].second}),
                               nullptr, p[j].data(), &run[q]);
  }
  // Unused slots held.
  const bool cosine_fall = shape[kFall] > 0.5;
  if (!cosine_fall)
    problem.SetManifold(p[0].data(), new ceres::SubsetManifold(kSlots, {kLogTail}));
  else {
    problem.SetParameterLowerBound(p[0].data(), kLogTail, std::log(0.01));
    problem.SetParameterUpperBound(p[0].data(), kLogTail, std::log(20 * (p[1][kT0] - p[0][kT0])));
  }
  for (int j = 1; j <= m; ++j) {
    const std::vector<int> fixed =
        j == m ? std::vector<int>{kLogTi, kRise, kAsymptote, kLogTau, kLogTail}
               : std::vector<int>{kSlope, kLogTail};
    problem.SetManifold(p[j].data(), new ceres::SubsetManifold(kSlots, fixed));
  }
  // Each onset (and the closing trough) stays within 0.3 of its breath's
  // period of its start: the search placed it, the solve refines it, and
  // onsets that crossed would turn the segments inside out.
  for (int j = 0; j <= m; ++j) {
    const double span = j < m ? p[j + 1][kT0] - p[j][kT0] : p[m][kT0] - p[m - 1][kT0];
    problem.SetParameterLowerBound(p[j].data(), kT0, p[j][kT0] - 0.3 * span);
    problem.SetParameterUpperBound(p[j].data(), kT0, p[j][kT0] + 0.3 * span);
  }
  // Bounds that keep the model meaningful: an inspiration within its breath,
  // a shape within the family, κ where g stays well conditioned.
  for (int j = 0; j < m; ++j) {
    const double span = p[j + 1][kT0] - p[j][kT0];
    problem.SetParameterLowerBound(p[j].data(), kLogTi, std::log(0.02 * span));
    problem.SetParameterUpperBound(p[j].data(), kLogTi, std::log(2.0 * span));
    problem.SetParameterLowerBound(p[j].data(), kLogTau, std::log(0.01));
    problem.SetParameterUpperBound(p[j].data(), kLogTau, std::log(20 * span));
  }
  // The shape's free slots: (κ, w) as the flow profile allows, and the pause
  // where this solve fits one, up to 60 % of the inspiratory time, with a
  // prior towards none. A pause shorter than the gap between two samples is
  // not observable: a family of exact fits then trades the pause against the
  // peak (the ramp's and the expiration's extrapolations leave the corner free
  // between the samples), and the prior chooses no pause, the corner where the
  // two meet. A pause the samples show outweighs it.
  const bool kappa_free = o.flow == FlowProfile::Auto || o.flow == FlowProfile::Decelerating;
  // A pause is a ventilator's: its flow is constant or decelerating, not sinusoidal.
  const bool mix_free = o.flow == FlowProfile::Auto && !pause;
  std::vector<int> held{kFall};  // the expiration's kind is chosen between solves
  if (!kappa_free) held.push_back(kKappa);
  if (!mix_free) held.push_back(kMix);
  if (!pause) held.push_back(kPause);
  if (!brake) held.push_back(kBrake);
  if (held.size() == kShapeSlots)
    problem.SetParameterBlockConstant(shape.data());
  else if (!held.empty())
    problem.SetManifold(shape.data(), new ceres::SubsetManifold(kShapeSlots, held));
  if (kappa_free) {
    problem.SetParameterLowerBound(shape.data(), kKappa, 0);
    problem.SetParameterUpperBound(shape.data(), kKappa, 12);
  }
  if (mix_free) {
    problem.SetParameterLowerBound(shape.data(), kMix, 0);
    problem.SetParameterUpperBound(shape.data(), kMix, 1);
  }
  if (brake) {  // the release over up to 10 τ (a flow nearly constant for most of the fall)
    problem.SetParameterLowerBound(shape.data(), kBrake, 0);
    problem.SetParameterUpperBound(shape.data(), kBrake, 10);
  }
  if (pause) {
    problem.SetParameterLowerBound(shape.data(), kPause, 0);
    problem.SetParameterUpperBound(shape.data(), kPause, 0.6);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<NoPause, 1, kShapeSlots>(new NoPause{1 / o.pause_prior}),
        nullptr, shape.data());
  }
  // Ceres logs through glog; a solve's own trouble is reported by its result
  // (its "Terminating: … consecutive invalid steps" is logged as an error,
  // and reached the terminal, glog's "Logging before InitGoogleLogging()"
  // with it, in a run of bench/breath_sweep).
  static const bool quiet = [] {
    FLAGS_minloglevel = google::GLOG_FATAL;
    return true;
  }();
  (void)quiet;
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  if (!ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) &&
      !ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE))
    so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  return summary.IsSolutionUsable() ? summary.final_cost : std::numeric_limits<double>::infinity();
}

}  // namespace breathcam::detail
