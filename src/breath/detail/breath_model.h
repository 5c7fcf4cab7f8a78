#pragma once
// The whole-breath model of breath_fit.h, as templates (Ceres evaluates them
// on jets): parameter slots and the piecewise curve of a run of breaths.
#include <array>
#include <cmath>
#include <vector>

namespace breathcam::detail {

// One segment's parameters. Breath segments use all but kSlope, except the
// run's first, whose kSlope is the asymptote of the previous expiration's
// tail before its onset (and, for a raised-cosine fall, kLogTail that fall's
// duration; held otherwise); the run's closing segment (after its last trough)
// uses kT0, kLevel and kSlope, the next inspiration's rise.
enum Slot { kT0, kLogTi, kLevel, kRise, kAsymptote, kLogTau, kSlope, kLogTail, kSlots };
// The run's inspiratory flow profile: g = (1 − w)·decaying(κ) + w·sinusoidal,
// over the first 1 − π of the inspiratory time; the last π of it is an
// end-inspiratory pause (no flow, the volume held): a ventilator's setting.
// kFall, held in every solve, chooses the expiration: 0 passive (exponential
// with time constant τ, its flow largest at the start), 1 a raised-cosine
// fall over a duration te in the kLogTau slot, then the level held (its flow
// starts and ends at zero: braked or driven expiration, a crank-driven phantom).
// kBrake, β ≥ 0, bends the passive expiration (kFall 0): the inspiratory
// muscles' pressure released linearly over β·τ rather than at once, so that
// the expiratory flow rises from zero to its peak at β·τ (0: passive as the
// single-compartment model has it).
enum ShapeSlot { kKappa, kMix, kPause, kFall, kBrake, kShapeSlots };

// (1 − e^(−κx)) / (1 − e^(−κ)), with its κ → 0 limit x (series below 1e-4).
template <typename T>
T decaying(const T& x, const T& kappa) {
  using std::abs;
  using std::expm1;
  if (abs(kappa) < T(1e-4)) return x + kappa * x * (T(1) - x) / T(2);
  return expm1(-kappa * x) / expm1(-kappa);
}

template <typename T>
T sinusoidal(const T& x) {
  using std::cos;
  return (T(1) - cos(T(M_PI) * x)) / T(2);
}

// The share of a passive expiration's volume left x = e/τ after its peak, the
// muscles released over β·τ: the lung's exponential response to that linear
// ramp, 1 − (x + e^(−x) − 1)/β while it lasts and e^(−x)·(e^β − 1)/β after;
// e^(−x) at β = 0 (series below 1e-4, so that ∂/∂β is right there).
template <typename T>
T passive_fall(const T& x, const T& beta) {
  using std::exp;
  using std::expm1;
  if (beta < T(1e-4)) {
    if (x < beta) return T(1) - x * x / (T(2) * beta) * (T(1) - x / T(3));
    return exp(-x) * (T(1) + beta / T(2) + beta * beta / T(6));
  }
  if (x < beta) return T(1) - (x + expm1(-x)) / beta;
  return exp(-x) * expm1(beta) / beta;
}

template <typename T>
T inspiratory_shape(const T& x, const T* shape) {
  using std::min;
  const T f = min(x / (T(1) - shape[kPause]), T(1));  // the share of the flow delivered so far
  return (T(1) - shape[kMix]) * decaying(f, shape[kKappa]) + shape[kMix] * sinusoidal(f);
}

// The value of breath segment p at time t (t ≥ its onset).
template <typename T>
T breath_value(const T* p, const T* shape, const T& t) {
  using std::exp;
  const T s = t - p[kT0], ti = exp(p[kLogTi]);
  using std::max;
  // x ≥ 0: a time before the onset (the solver trying onsets) is the onset's level.
  if (s < ti) return p[kLevel] + p[kRise] * inspiratory_shape(max(s / ti, T(0)), shape);
  const T peak = p[kLevel] + p[kRise];
  if (shape[kFall] > T(0.5)) {
    using std::min;
    const T x = min((s - ti) / exp(p[kLogTau]), T(1));
    return p[kAsymptote] + (peak - p[kAsymptote]) * (T(1) - sinusoidal(x));
  }
  return p[kAsymptote] +
         (peak - p[kAsymptote]) * passive_fall((s - ti) / exp(p[kLogTau]), shape[kBrake]);
}

// Before the run's first onset: the previous expiration's tail, with the
// first breath's τ, towards the asymptote held in its kSlope slot; for a
// raised-cosine fall, a fall of its own duration (kLogTail: the previous
// breath's, not the first's) ending at the onset, from the level in kSlope.
template <typename T>
T before_run(const T* first, const T* shape, const T& t) {
  using std::exp;
  if (shape[kFall] > T(0.5)) {
    using std::min;
    const T x = min((first[kT0] - t) / exp(first[kLogTail]), T(1));
    return first[kLevel] + (first[kSlope] - first[kLevel]) * sinusoidal(x);
  }
  return first[kSlope] +
         (first[kLevel] - first[kSlope]) * exp((first[kT0] - t) / exp(first[kLogTau]));
}

// After the run's last trough: the next inspiration, as long as the last
// breath's, of the run's shape, its rise held in the closing segment's kSlope.
template <typename T>
T after_run(const T* last, const T* closing, const T* shape, const T& t) {
  using std::exp;
  using std::min;
  const T x = min((t - closing[kT0]) / exp(last[kLogTi]), T(1));
  return closing[kLevel] + closing[kSlope] * inspiratory_shape(x, shape);
}

using Params = std::vector<std::array<double, kSlots>>;
using Shape = std::array<double, kShapeSlots>;

}  // namespace breathcam::detail
