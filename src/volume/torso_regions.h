#pragma once
/// Regions of the torso in the fused height grid (issue 17): thorax and
/// abdomen, split across the body's long axis, and the patient's left and
/// right, split along it. Every cell of the grid belongs to exactly one strip
/// and one side, so the regions' volumes add up to grid_volume_ml exactly.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "volume/height_grid.h"

namespace breathcam {

/// The body's axes on the mattress plane (world metres). The patient lies
/// supine, facing +z: their right is z × head.
struct TorsoAxes {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< the torso cells' centroid (x, y)
  Eigen::Vector2d head{1, 0};       ///< unit vector along the body, towards the head
  double s_min_m = 0, s_max_m = 0;  ///< the grid's (the ROI's) extent along `head`, from `centre`
  Eigen::Vector2d right() const { return {-head.y(), head.x()}; }  ///< z × head
};

struct TorsoAxesOptions {
  /// Torso cells: those at least this share of the grid's top height (its
  /// 98th percentile, so that a few outliers do not set it).
  double torso_height_share = 0.3;
  /// The long axis has two ends; the head is the one within 90° of this
  /// direction (world x, y). The simulator lays the body along +x; a real
  /// rig's board may lie any way, so this is a flag (`--head-toward`).
  Eigen::Vector2d head_toward{1, 0};
};

/// The torso's axes from one fused grid (holes filled): the principal axis of
/// the torso cells, weighted by height. Throws Error when the grid holds fewer
/// than 20 torso cells.
TorsoAxes find_torso_axes(const HeightGrid& grid, const TorsoAxesOptions& options = {});

/// Cells → strips: strip k holds the cells whose centre lies at
/// s ∈ [s0 + k·w, s0 + (k+1)·w) along the head axis (s measured from the
/// axes' centre; the first and last strips reach to the grid's ends), each
/// strip split into the patient's left (even index 2k) and right (2k + 1).
class StripLayout {
 public:
  StripLayout(const HeightGrid& geometry, const TorsoAxes& axes, double strip_m);
  int strips() const { return strips_; }
  double s0_m() const { return s0_; }
  double strip_m() const { return w_; }
  /// Centre of strip k along the head axis, m from the axes' centre.
  double strip_centre_m(int k) const { return s0_ + (k + 0.5) * w_; }
  /// The grid's volume per strip and side, mL: 2 × strips() values
  /// (left, right, left, right, …); cells without data count 0.
  std::vector<double> volumes_ml(const HeightGrid& grid) const;

 private:
  int nx_ = 0, ny_ = 0, strips_ = 0;
  double s0_ = 0, w_ = 0, cell_area_ml_per_m_ = 0;
  std::vector<int> bin_;  // per cell: 2·strip + side
};

struct RegionSplitOptions {
  /// The thorax–abdomen line, m along the head axis from the torso's centre;
  /// unset: found from the motion (`--thorax-abdomen-line`).
  std::optional<double> line_m;
  /// A dip in the breathing amplitude along the body is taken as the line
  /// when it falls below this share of the smaller of the two peaks it
  /// separates; otherwise the line is the ROI's midpoint along the body (the
  /// torso cells' own would count a head that the ROI holds).
  double max_dip_share = 0.8;
  /// Both peaks must move at least this share of the most moving part (a
  /// region, not a ripple of the sensor's noise in a still part).
  double min_peak_share = 0.25;
  double smoothing_m = 0.012;  ///< the amplitude profile's smoothing (Gaussian SD)
};

/// Where the thorax ends and the abdomen begins, and why there.
struct RegionSplit {
  double line_m = 0;  ///< along the head axis from the centre; s ≥ line_m is thorax
  std::string from;   ///< "motion", "shape" (the ROI's midpoint along the body) or "option"
};

/// strips_over_time: one StripLayout::volumes_ml vector a sample. The
/// breathing amplitude of strip k is the part of its volume (both sides) that
/// the whole curve and its quadrature (the curve's time derivative) explain by
/// least squares: motion with the breath at any phase, which the sensor's
/// noise averages out of.
RegionSplit find_region_split(const std::vector<std::vector<double>>& strips_over_time,
                              const StripLayout& layout, const TorsoAxes& axes,
                              const RegionSplitOptions& options = {});

/// One sample's regional volumes, mL: thorax + abdomen = left + right = the
/// grid's volume.
struct RegionVolumes {
  double thorax_ml = 0, abdomen_ml = 0, left_ml = 0, right_ml = 0;
};
RegionVolumes region_volumes(const std::vector<double>& strip_volumes, const StripLayout& layout,
                             const RegionSplit& split);

struct TorsoRegionOptions {
  bool enabled = true;     ///< `--no-regions`: no regional curves
  double strip_m = 0.003;  ///< strips across the body, m (the grid's cell is a sensible width)
  /// The thorax–abdomen line is found from this much of the recording's
  /// start (or all of it, when shorter); later samples are split there as
  /// they come, so memory does not grow with the strips.
  double split_seconds = 60;
  TorsoAxesOptions axes;
  RegionSplitOptions split;
};

/// The regional curves of a recording, or why there are none.
struct TorsoRegionCurves {
  std::string failed;  ///< empty: the curves are there
  TorsoAxes axes;
  RegionSplit split;
  std::vector<RegionVolumes> samples;  ///< one for each grid added, in order
};

/// Streaming: the axes from the first grid added, each grid's strips, the
/// line from the first split_seconds, then each sample's regional volumes.
class TorsoRegionRecorder {
 public:
  explicit TorsoRegionRecorder(TorsoRegionOptions options = {});
  ~TorsoRegionRecorder();
  /// One fused grid (holes filled) a volume sample, in time order.
  void add(double t_s, const HeightGrid& fused);
  /// The curves so far (the line decided from what came, if not yet).
  TorsoRegionCurves finish();
  /// Each sample's regional volumes so far, in the order added, once the line
  /// is decided (after split_seconds); null before, or when the regions failed.
  const std::vector<RegionVolumes>* decided_samples() const {
    return decided_ && out_.failed.empty() ? &out_.samples : nullptr;
  }

 private:
  void decide();
  TorsoRegionOptions o_;
  TorsoRegionCurves out_;
  std::optional<StripLayout> layout_;
  std::vector<std::vector<double>> pending_;  // strips of samples before the line is known
  double t_first_ = 0;
  bool decided_ = false;
};

}  // namespace breathcam
