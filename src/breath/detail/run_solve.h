#pragma once
// Internal to breath: the least squares of one run of breaths, the model of
// breath_model.h fitted to its samples by Ceres, and the residuals under a
// run's model (breath_fit.cpp chooses between the models it solves).
#include <vector>

#include "breath/breath_fit.h"
#include "breath/detail/breath_model.h"
#include "io/types.h"

namespace breathcam::detail {

/// Solves one run: p (its segments) and shape hold the start and the result;
/// the samples in [ta, tb] (s), each of σ sigma (mL), the hierarchical priors
/// and bounds of o. pause: the end-inspiratory pause is fitted; brake: the
/// passive expiration's braking β (each else held at shape's value). Returns
/// the final cost (half the χ²), or infinity when the solution is not usable.
double solve_run(const std::vector<VolumeSample>& curve, double ta, double tb, double sigma,
                 Params& p, Shape& shape, const BreathFitOptions& o, bool pause,
                 bool brake = false);

/// Breath k's samples, [onset k, onset k + 1): the sum of their squared
/// residuals (mL²) under the run's model, and their number in *count.
double sum_squares_between(const std::vector<VolumeSample>& curve, const Params& p,
                           const Shape& shape, int k, int* count);

/// Every sample's residual in [ta, tb], in units of sigma, under the run's
/// model p, each sample in the segment its time falls in, as the solve has it.
std::vector<double> residuals_within(const std::vector<VolumeSample>& curve, double ta, double tb,
                                     double sigma, const Params& p, const Shape& shape);

}  // namespace breathcam::detail
