#pragma once
/// The mattress around the patient as a free reference: it is the plane
/// z = 0, so whatever a camera's depth says about it is that camera's error.
#include <array>

#include "io/types.h"
#include "volume/height_grid.h"

namespace breathcam {

struct MattressReferenceOptions {
  double margin_m = 0.12;      ///< the ring of mattress used: up to this far outside the ROI
  double tolerance_m = 0.015;  ///< points within this of z = 0 count as mattress
  int min_points = 200;        ///< fewer: no correction (returns zeros, ok = false)
  /// The common error's model (DepthCorrection), nested: 0 offset + radial
  /// term; 1 and a tilt; 2 and the quadratic terms; 3 and the cubic ones.
  /// −1 (the default): the order whose estimate of the mean height error over
  /// the ROI has the least mean squared error, as the data say (a focused
  /// information criterion: docs/volume.md). `--mattress-field`.
  int field_order = -1;
};

struct MattressFit {
  DepthCorrection correction;  ///< of `order`
  int order = 0;
  int points = 0;
  double rms_mm = 0;  ///< scatter of the mattress about z = 0 after the highest order fitted
  bool ok = false;
  /// Every order's fit, and its estimate of the mean height error over the
  /// ROI (mm) with that estimate's variance from the mattress's scatter (mm²).
  /// With a given field_order, the orders above it repeat it (not fitted).
  std::array<DepthCorrection, 4> by_order;
  std::array<double, 4> roi_shift_mm{}, roi_shift_var_mm2{};
};

/// Fits the depth shift common to this frame that puts the mattress ring
/// around `roi` back on z = 0. With field_order −1 the order is chosen from
/// this frame alone (FieldOrderChooser chooses over a recording).
MattressFit fit_mattress_reference(const DepthImage& depth, const CameraParameters& camera,
                                   const Roi& roi, const MattressReferenceOptions& options = {});

/// Chooses one camera's field order over the frames seen so far: the order
/// whose ROI estimate has the least mean squared error, its squared bias
/// estimated by its mean squared difference from the cubic's, less the
/// variance that difference has from noise alone (nested least squares:
/// the difference of the two variances), never below 0.
class FieldOrderChooser {
 public:
  /// Adds one frame's fit (ok); returns the order to use for it.
  int add(const MattressFit& fit);

 private:
  std::array<double, 4> d2_{}, var_{};
};

namespace detail {
struct CameraRays;
/// The pixels of one camera that can see the mattress ring around a ROI: those
/// whose ray meets the plane z = 0 inside the ring. Fixed for a rig and a ROI.
struct MattressPixels {
  std::vector<uint32_t> index;          ///< pixel index
  std::vector<float> g, half_r2, x, y;  ///< world z per metre of depth; DepthCorrection's r², x, y
  float centre_z = 0;                   ///< camera centre height
  /// The mean over the ROI's floor (the pixels whose rays meet z = 0 inside
  /// it, each weighted by its footprint there) of g·φₖ, the height a unit of
  /// each basis function of the shift puts there. Zero without such pixels.
  std::array<double, 10> focus{};
  /// Σ aaᵀ over every pixel above, a its row of the fit's design (lower
  /// triangle, column-major 10 × 10): a frame subtracts the pixels it leaves out.
  std::array<double, 100> gram{};
};
MattressPixels mattress_pixels(const CameraRays& rays, const Roi& roi,
                               const MattressReferenceOptions& options);
/// The fit over those pixels only: one pass, gated by the tolerance.
MattressFit fit_mattress_reference(const DepthImage& depth, const MattressPixels& pixels,
                                   const MattressReferenceOptions& options);
}  // namespace detail

}  // namespace breathcam
