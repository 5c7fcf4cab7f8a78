#pragma once
// The processing pipeline shared by process, validate and demo: frames →
// volume curve (heightfield or poisson) → breath analysis → outputs.
#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "breath/breath_analysis.h"
#include "breath/regional_breaths.h"
#include "breath/tidal_flow.h"
#include "io/frame_source.h"
#include "io/types.h"
#include "report/report_json.h"
#include "volume/poisson_volume.h"
#include "volume/torso_regions.h"

namespace breathcam {
class HeightfieldVolume;
}

namespace breathcam::app {

struct PipelineOptions {
  std::string method = "heightfield";
  double cell_mm = 3.0;
  bool no_mattress = false;
  /// The mattress reference's field: "auto" (chosen by the data) or an order 0–3
  /// (MattressReferenceOptions::field_order).
  std::string mattress_field = "auto";
  double min_coverage = 0.5;
  int64_t save_frame = -1;
  double max_step_mm = 20;
  int jobs = 0;
  PoissonVolumeOptions poisson;
  BreathOptions breath;        ///< the breath analysis of the curve
  TorsoRegionOptions regions;  ///< heightfield: thorax/abdomen, left/right curves
  bool progress = true;        ///< progress lines on stderr
};

struct PipelineResult {
  Roi roi;
  std::string roi_from;
  std::vector<VolumeSample> curve;
  std::vector<std::string> warnings;  ///< the volume stage's
  std::vector<std::string> cameras_used;
  double coverage = 0;  ///< heightfield: mean share of the ROI seen
  double seconds = 0;   ///< processing time
  BreathSummary breaths;
  /// heightfield: the regional curves (one RegionVolumes a curve sample), or
  /// why there are none; poisson: none (failed says so).
  TorsoRegionCurves regions;
  std::optional<RegionalSummary> regional;  ///< the breaths' regional figures, with regions
  std::vector<BreathFlow> flows;            ///< the breaths' tidal flow indices, in order
};

/// The heightfield volume stage of run_pipeline, a frame at a time (for
/// `monitor`): the same options, the same coverage rule, the same samples.
class HeightfieldStage {
 public:
  HeightfieldStage(const std::vector<CameraInfo>& cameras, const Rig& rig, const Roi& roi,
                   const PipelineOptions& options, const std::string& out_dir);
  ~HeightfieldStage();
  /// The samples this frame made computable (those with enough coverage).
  std::vector<VolumeSample> push(const Frame& frame);
  std::vector<VolumeSample> finish();
  const std::vector<VolumeSample>& samples() const { return samples_; }  ///< all so far
  /// The volume stage's warnings (stopped cameras, …) and the dropped samples'.
  std::vector<std::string> warnings() const;
  std::vector<std::string> cameras_used() const;
  std::vector<std::string> cameras_stopped() const;  ///< left out now
  double mean_coverage() const;
  /// The regional curves of the samples so far (options.regions).
  TorsoRegionCurves regions();
  /// The regional volumes not taken yet, once the thorax–abdomen line is
  /// decided: the k-th value ever taken belongs to the k-th sample ever given
  /// out (so the first take after the line is decided holds all the earlier
  /// samples'). Empty before, without regions, or when they failed.
  std::vector<RegionVolumes> take_regions();

 private:
  std::unique_ptr<HeightfieldVolume> volume_;
  std::unique_ptr<TorsoRegionRecorder> regions_;  // null: off
  double min_coverage_;
  std::vector<VolumeSample> samples_, fresh_;
  double coverage_sum_ = 0;
  int64_t dropped_ = 0, index_ = 0;
  size_t regions_taken_ = 0;
};

/// Makes a fresh source of the recording's frames (called again for the
/// automatic ROI's look at the first seconds).
using SourceFactory = std::function<std::unique_ptr<FrameSource>()>;

/// roi: std::nullopt → found automatically. `out_dir` receives --save-frame files.
/// Throws Error when no volume sample could be computed.
PipelineResult run_pipeline(const SourceFactory& make_source, const Rig& rig,
                            std::optional<Roi> roi, const PipelineOptions& options,
                            const std::string& label, const std::string& out_dir);
/// result.regional from result.regions, curve and breaths (nothing when the
/// regions failed), and result.flows (the tidal flow indices of the breaths).
void add_breath_details(PipelineResult& result);
/// volume.csv, report.json, volume.svg, roi.json; returns report.json's context.
ReportContext write_pipeline_outputs(const std::string& out_dir, const std::string& label,
                                     const PipelineOptions& options, const PipelineResult& result);
void print_pipeline_summary(const PipelineOptions& options, const PipelineResult& result);
/// The heightfield stage's regional curves as the breath analysis and the
/// exports take them: one value a sample each (empty without regions).
RegionalCurves regional_curves(const std::vector<RegionVolumes>& samples);
RegionalCurves regional_curves(const TorsoRegionCurves& regions);
/// The regional columns of a volume.csv (breathcam's own, a belt pair's, the
/// simulator's truth): thorax_ml and abdomen_ml, and left_ml and right_ml
/// when both are there. A column without its partner is left out, with a
/// line in `notes` saying so; none at all: empty curves. Throws Error as
/// read_volume_columns does.
RegionalCurves read_regional_curves(const std::string& path, std::vector<std::string>& notes);
std::string roi_flag(const Roi& roi);
/// The --roi flag's six numbers (xmin,ymin,zmin,xmax,ymax,zmax, m) as a box;
/// throws Error unless there are six and min < max on every axis.
Roi parse_roi_flag(const std::vector<double>& values);
/// A session's depth frames (no IR or colour): the source process, validate
/// and monitor read. `session` must outlive the factory.
SourceFactory session_depth_frames(const Session& session);
/// --method and the methods' flags, shared by the commands that process.
void add_pipeline_flags(CLI::App* cmd, PipelineOptions& o, bool with_method = true);
/// --inspiratory-flow (default flow_default) and --no-breath-fit, into o.
void add_breath_fit_flags(CLI::App* cmd, BreathFitOptions& o, const std::string& flow_default);

}  // namespace breathcam::app
