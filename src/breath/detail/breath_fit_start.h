#pragma once
// The start of a breath's least squares, by search (breath_fit.cpp).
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

}  // namespace breathcam::detail
