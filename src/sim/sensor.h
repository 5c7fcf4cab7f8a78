#pragma once
/// Turns an exact depth rendering into what a time-of-flight camera reports.
#include <cstdint>

#include "io/types.h"
#include "sim/camera.h"
#include "sim/rasterize.h"

namespace breathcam::sim {

/// The sensor noise model itself: io/sensor_noise.h (shared with the processing).

/// Common-mode depth shift of one frame, mm: added to every pixel, plus
/// radial_mm·r² where r = 1 at the image corners.
struct CommonShift {
  double offset_mm = 0;
  double radial_mm = 0;
  /// A smooth field across the image, mm, in x = (u − cx)/rx, y = (v − cy)/ry
  /// (±1 at the edges): tilt_x·x + tilt_y·y + wave_mm·sin(wave_kx·x + wave_ky·y + wave_phase).
  double tilt_x_mm = 0, tilt_y_mm = 0;
  double wave_mm = 0, wave_kx = 0, wave_ky = 0, wave_phase = 0;
};

/// Applies the sensor model to a clean render: range and incidence limits,
/// depth-edge jitter and flying pixels, axial noise, dropouts, common shifts,
/// 1 mm quantisation. Deterministic for a given seed.
DepthImage apply_sensor(const DepthRender& clean, const Intrinsics& in, const SensorModel& model,
                        const CommonShift& shift, uint64_t seed);

}  // namespace breathcam::sim
