#pragma once
/// Active-infrared image of the scene, pixel-aligned with depth, showing the
/// calibration board when it lies on the mattress.
#include <cstdint>

#include "calib/board_geometry.h"
#include "io/types.h"
#include "sim/camera.h"
#include "sim/rasterize.h"
#include "sim/scene.h"

namespace breathcam::sim {

struct IrModel {
  double gain = 230;             ///< 8-bit level of white paper at 1 m, normal incidence
  double noise_sigma = 1.5;      ///< grey levels
  int supersample = 4;           ///< samples per pixel side on the mattress plane (anti-aliasing)
  double blur_sigma_px = 0.5;    ///< optics
  double board_px_per_m = 8000;  ///< resolution of the printed pattern
};

/// Renders the IR image for the clean render of `scene` seen by `cam`.
/// Intensity ∝ albedo·cos θ / r² (the camera is the light source).
GreyImage render_ir(const DepthRender& clean, const Scene& scene, const SimCamera& cam,
                    const IrModel& model, uint64_t seed);

}  // namespace breathcam::sim
