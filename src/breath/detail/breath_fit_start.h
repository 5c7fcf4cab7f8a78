#pragma once
// The start of a breath's least squares, by search (breath_fit.cpp).
#include <utility>
#include <vector>

#include "breath/breath_fit.h"
#include "breath/detail/breath_model.h"
#include "io/types.h"

namespace breathcam::detail {

// A start for one breath, found by search rather than taken from the
// guesses (which at low SNR sit in another basin of the least squares): over
// a fixed window from just past the previous peak to just before the guessed
// end, every onset t0 and peak t0 + ti on a grid, every τ of a geometric
// ladder and each shape the flow profile allows (up to three), with the
// levels solved exactly (variable projection): before t0 the previous
// expiration cE + ca·e^(−(t − ta)/τ), then the model. A coarse pass, then a
// fine one around its best.
struct GridStart {
  double t0 = 0, ti = 0, tau = 0, level = 0, rise = 0, asymptote = 0, sse = 0;
  Shape shape{0, 0, 0, 0};
  bool ok = false;
};

/// g: the breath's guess, prev: the previous breath of its run (or null);
/// dt: the curve's median sampling interval (s); pause: the end-inspiratory
/// pause's share of the inspiratory time in every shape tried; cosine_fall:
/// expiration as a raised-cosine fall (kFall), its duration on a ladder of the
/// breath's period, instead of the exponential's τ.
GridStart grid_start(const std::vector<VolumeSample>& curve, const BreathGuess& g,
                     const BreathGuess* prev, double dt, FlowProfile flow, double pause = 0,
                     bool cosine_fall = false);

// The samples with ta ≤ t ≤ tb (curve in time order): [first, end).
std::pair<std::vector<VolumeSample>::const_iterator, std::vector<VolumeSample>::const_iterator>
samples_within(const std::vector<VolumeSample>& curve, double ta, double tb);

// The start of a run of m breaths, guesses[first_guess …]: each breath's
// onset and peak searched on its own window (grid_start), the run's flow
// shape the most common of theirs (with the given pause share and the
// expiration's kind), the previous expiration's tail, and the last trough by
// a scan. dt: the curve's median sampling interval (s). p gets m + 1
// segments (the last the run's closing one), shape the run's.
void start_run(const std::vector<VolumeSample>& curve, const std::vector<BreathGuess>& guesses,
               size_t first_guess, int m, double dt, double pause, bool cosine_fall,
               const BreathFitOptions& o, Params& p, Shape& shape);

}  // namespace breathcam::detail
