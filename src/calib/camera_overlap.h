#pragma once
/// Depth averaged over frames, and how well two calibrated cameras agree on
/// the surface both see: the rig's check on the bed.
#include <cstdint>
#include <vector>

#include "io/types.h"

namespace breathcam {

/// Depth averaged over frames, metres (0 = never measured): less noise for checks.
struct MeanDepth {
  int width = 0, height = 0;
  std::vector<float> m;
  float at(int u, int v) const { return m[static_cast<size_t>(v) * width + u]; }
};

/// Agreement of two calibrated cameras on the surface both see: b's points,
/// moved into a's frame, against a's depth interpolated where they fall,
/// along a's optical axis. Pixels near depth edges, and differences over
/// 20 mm (a sees another surface there), are left out.
struct OverlapStats {
  int64_t pixels = 0;
  double rms_mm = 0;
  double mean_mm = 0;  ///< signed: b farther than a is positive
};
OverlapStats camera_overlap(const MeanDepth& depth_a, const CameraParameters& a,
                            const MeanDepth& depth_b, const CameraParameters& b);

/// Accumulates depth frames into a MeanDepth.
class DepthAverager {
 public:
  void add(const DepthImage& d);
  MeanDepth mean() const;

 private:
  int width_ = 0, height_ = 0;
  std::vector<double> sum_;
  std::vector<int> count_;
};

}  // namespace breathcam
