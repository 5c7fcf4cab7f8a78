#pragma once
/// The mattress around the patient as a free reference: it is the plane
/// z = 0, so whatever a camera's depth says about it is that camera's error.
#include "io/types.h"
#include "volume/height_grid.h"

namespace breathcam {

struct MattressReferenceOptions {
  double margin_m = 0.12;      ///< the ring of mattress used: up to this far outside the ROI
  double tolerance_m = 0.015;  ///< points within this of z = 0 count as mattress
  int min_points = 200;        ///< fewer: no correction (returns zeros, ok = false)
};

struct MattressFit {
  DepthCorrection correction;
  int points = 0;
  double rms_mm = 0;  ///< scatter of the mattress about z = 0 after correction
  bool ok = false;
};

/// Fits the depth shift common to this frame (offset + radial term) that puts
/// the mattress ring around `roi` back on z = 0.
MattressFit fit_mattress_reference(const DepthImage& depth, const CameraParameters& camera,
                                   const Roi& roi, const MattressReferenceOptions& options = {});

namespace detail {
struct CameraRays;
/// The pixels of one camera that can see the mattress ring around a ROI: those
/// whose ray meets the plane z = 0 inside the ring. Fixed for a rig and a ROI.
struct MattressPixels {
  std::vector<uint32_t> index;    ///< pixel index
  std::vector<float> g, half_r2;  ///< world z per metre of depth; radial coordinate
  float centre_z = 0;             ///< camera centre height
};
MattressPixels mattress_pixels(const CameraRays& rays, const Roi& roi,
                               const MattressReferenceOptions& options);
/// The fit over those pixels only: one pass, gated by the tolerance.
MattressFit fit_mattress_reference(const DepthImage& depth, const MattressPixels& pixels,
                                   const MattressReferenceOptions& options);
}  // namespace detail

}  // namespace breathcam
