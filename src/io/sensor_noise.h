#pragma once
/// What is known of a time-of-flight sensor's noise, shared by the simulator
/// (to make it) and the processing (to weigh measurements by it).

#include <cmath>

namespace breathcam {

/// θ²/(π/2 − θ)², the incidence term of the Kinect v2 axial noise model (θ in radians).
inline double kinect_incidence_term(double theta_rad) {
  const double r = theta_rad / (1.57079632679489661923 - theta_rad);
  return r * r;
}

/// Kinect v2 axial noise σ in mm at depth z (m) with incidence term g (see
/// kinect_incidence_term), after Fankhauser et al. 2015:
/// σz = 1.5 − 0.5z + 0.3z² + 0.1·z^1.5·θ²/(π/2 − θ)².
template <class T>
inline T kinect_axial_sigma_mm(T z_m, T incidence_term) {
  return T(1.5) - T(0.5) * z_m + T(0.3) * z_m * z_m +
         T(0.1) * z_m * std::sqrt(z_m) * incidence_term;
}

}  // namespace breathcam
