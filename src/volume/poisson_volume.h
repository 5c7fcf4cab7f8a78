#pragma once
/// Method `poisson`, the paper's pipeline: each camera's depth → world points
/// → merged cloud cropped to the ROI → Statistical Outlier Removal → normals
/// oriented by minimum spanning tree → screened Poisson → trimmed by density →
/// closed against the reference plane z = 0 → volume.
#include <string>
#include <vector>

#include "io/frame_source.h"
#include "io/types.h"
#include "surface/depth_to_points.h"
#include "surface/normals.h"
#include "surface/outlier_removal.h"
#include "surface/poisson_reconstruction.h"
#include "volume/frame_sync.h"
#include "volume/mattress_reference.h"
#include "volume/mesh_volume.h"

namespace breathcam {

struct PoissonVolumeOptions {
  /// Cancel each camera's common depth shift with the mattress (not in the
  /// paper, whose recordings it cannot correct; same model as `heightfield`).
  bool mattress_reference = true;
  MattressReferenceOptions mattress;
  OutlierRemovalOptions outliers;
  NormalOptions normals;
  PoissonOptions poisson;
  DepthToPointsOptions points;
  MeshVolumeOptions closing;
  double max_gap_s = 0.5;  ///< a camera silent this long is left out until it returns
};

/// One sample's reconstruction, with what a person may want to look at.
struct PoissonSample {
  VolumeSample sample;
  PointCloud cloud;   ///< merged, cropped, outliers removed, oriented normals
  TriangleMesh mesh;  ///< trimmed Poisson surface
  HeightGrid closed;  ///< the mesh closed against z = 0, seen from above
  int points_in = 0;  ///< merged points inside the ROI before outlier removal
  /// Seconds spent in each step (for benchmarks and the progress report).
  struct Timings {
    double points = 0, outliers = 0, normals = 0, poisson = 0, closing = 0;
  } seconds;
};

/// Holds the rig's cameras for one ROI. compute() is const and thread-safe:
/// samples can be computed in parallel.
class PoissonVolume {
 public:
  PoissonVolume(const std::vector<CameraInfo>& cameras, const Rig& rig, const Roi& roi,
                PoissonVolumeOptions options = {});
  /// Volume from one frame set (FrameSync). Throws if the ROI holds too few points.
  PoissonSample compute(const FrameSet& set) const;
  const PoissonVolumeOptions& options() const { return o_; }

 private:
  std::vector<CameraParameters> params_;
  std::vector<detail::MattressPixels> mattress_px_;
  Roi roi_;
  PoissonVolumeOptions o_;
};

}  // namespace breathcam
