#pragma once
/// Method `heightfield` (the default, real time): a torso lying on a bed is a
/// height field over the mattress. Every camera's depth is drawn onto a grid
/// on the mattress plane, the cameras' grids are brought to common instants
/// and fused by their noise, small holes are filled, and height × area is
/// summed inside the ROI.
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "io/frame_source.h"
#include "io/types.h"
#include "volume/camera_rays.h"
#include "volume/height_grid.h"
#include "volume/mattress_reference.h"
#include "volume/stream_clock.h"

namespace breathcam {

struct HeightfieldOptions {
  /// With the mattress field's order chosen by the data, each camera's is
  /// chosen from this many of its first frames' fits (or three times as many
  /// frames in all, should a camera be silent); they are held back till then.
  int field_order_frames = 30;
  double cell_m = 0.003;     ///< grid cell side, m (a Kinect v2 pixel is about 3 mm at 1 m)
  double max_step_m = 0.02;  ///< no surface across a depth step larger than this
  int hole_fill_cells = 8;   ///< fill holes up to this many cells from data
  double max_gap_s = 0.5;    ///< a camera silent this long is left out until it returns
  /// A camera's frame this little before a sample's instant stands for it
  /// as it is (its time in the sample's taps), not interpolated with the
  /// next: a live sample need not wait a whole interval for a camera whose
  /// frames the capture jitter puts just before the reference's (3 σ of two
  /// cameras' difference at 1 ms jitter each). s; 0: always interpolate.
  double hold_s = 0.004;
  /// The reference camera is looked at again every this many seconds of
  /// stream, as the cameras' phases drift apart (their clocks differ by tens
  /// of ppm); 0: chosen once.
  double reference_recheck_s = 10;
  bool mattress_reference = true;  ///< cancel each camera's common depth shift with the mattress
  MattressReferenceOptions mattress;
};

/// Streaming: frames in (each camera's in capture order), volume samples out.
/// One sample for each frame of the reference camera, computed once every
/// other camera has a frame at or after that instant (or within hold_s
/// before it), by linear interpolation in time of each camera's grid. The
/// reference is the camera whose frames the others follow soonest (from
/// every camera's first five frames, so the first samples wait for those),
/// which keeps a live sample's wait for the other cameras short; it is
/// looked at again every reference_recheck_s as the phases drift, and the
/// next one is chosen by the same rule when it stops. A lost frame only
/// widens that interval; no spike. When the data choose the mattress field
/// (MattressReferenceOptions::field_order −1), the first field_order_frames
/// frames of each camera are held back until its order is chosen.
class HeightfieldVolume {
 public:
  HeightfieldVolume(std::vector<CameraInfo> cameras, const Rig& rig, const Roi& roi,
                    HeightfieldOptions options = {});

  /// Feeds one frame; returns the samples that became computable.
  std::vector<VolumeSample> push(const Frame& frame);
  /// Flushes what remains at the end of the recording.
  std::vector<VolumeSample> finish();

  const std::vector<std::string>& warnings() const { return clock_.warnings(); }
  /// Cameras that contributed at least one frame.
  std::vector<std::string> cameras_used() const { return clock_.cameras_used(); }
  /// Cameras left out now because they stopped sending.
  std::vector<std::string> cameras_stopped() const { return clock_.cameras_stopped(); }
  /// Called for every sample as it is computed, with that sample's fused grid
  /// (holes filled) and the share of the ROI's cells some camera measured
  /// (before hole filling). push() may return several samples at once; only
  /// the observer sees each one's own grid and coverage.
  using SampleObserver =
      std::function<void(const VolumeSample& sample, const HeightGrid& fused, double coverage)>;
  void set_observer(SampleObserver observer) { observer_ = std::move(observer); }
  /// The fused grid's geometry (and the most recent sample's heights).
  const HeightGrid& last_grid() const { return fused_; }
  /// Coverage of the most recent sample.
  double last_coverage() const { return coverage_; }

 private:
  struct Timed {
    double t;
    HeightGrid grid;
  };
  using Stream = std::deque<Timed>;  // one camera's grids still needed for interpolation
  VolumeSample compute(double t);
  void drop_old(double t);
  void add_reference_frames();
  void add_pending(double t);
  std::vector<VolumeSample> process(const Frame& frame, const DepthCorrection& correction);
  std::vector<VolumeSample> choose_field_orders();

  std::vector<CameraInfo> cameras_;
  std::vector<CameraParameters> params_;
  std::vector<detail::CameraRays> rays_;
  std::vector<PixelBox> grid_box_;
  std::vector<detail::MattressPixels> mattress_px_;
  // When the data choose the mattress field's order (field_order −1): each
  // camera's is chosen once, from its first frames, which are held back until
  // then so that no sample changes model midway (a step in the curve).
  struct Held {
    Frame frame;
    MattressFit fit;
  };
  std::vector<Held> held_;
  std::vector<int> field_order_;  // per camera; empty until chosen
  Roi roi_;
  HeightfieldOptions o_;
  std::vector<Stream> streams_;
  std::deque<double> pending_;
  detail::StreamClock clock_;
  HeightGrid fused_;
  double coverage_ = 0;
  SampleObserver observer_;
};

/// Enclosed volume of a fused grid, mL: Σ height × cell area (holes already filled).
double grid_volume_ml(const HeightGrid& grid);

}  // namespace breathcam
