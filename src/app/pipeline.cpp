// The processing pipeline shared by process, validate and demo.
#include <chrono>
#include <cstdlib>
#include <deque>
#include <future>
#include <thread>
#include <utility>

#include <unistd.h>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "app/breath_summary.h"
#include "app/pipeline.h"
#include "breath/breath_analysis.h"
#include "io/camera_file.h"
#include "io/error.h"
#include "io/frame_source.h"
#include "io/session.h"
#include "io/volume_csv.h"
#include "report/report_json.h"
#include "report/volume_plot.h"
#include "surface/ply.h"
#include "surface/threads.h"
#include "volume/auto_roi.h"
#include "volume/heightfield_volume.h"
#include "volume/poisson_volume.h"

namespace fs = std::filesystem;

namespace breathcam::app {

namespace {

struct Curve {
  std::vector<VolumeSample> samples;
  std::vector<std::string> warnings;
  std::vector<std::string> cameras_used;
  double coverage_sum = 0;  // heightfield only
  int64_t dropped = 0;
  TorsoRegionCurves regions;
};

void save_frame(const fs::path& out, int64_t n, const PointCloud& cloud, const TriangleMesh& mesh) {
  char stem[64];
  std::snprintf(stem, sizeof stem, "frame_%06lld", static_cast<long long>(n));
  const fs::path c = out / (std::string(stem) + "_cloud.ply"),
                 m = out / (std::string(stem) + "_mesh.ply");
  fs::create_directories(out);
  write_ply(c.string(), cloud);
  write_ply(m.string(), mesh);
  std::fprintf(stderr, "\nprocess: sample %lld: wrote %s (%zu points) and %s (%zu triangles)\n",
               static_cast<long long>(n), c.string().c_str(), cloud.size(), m.string().c_str(),
               mesh.triangles.size());
}

// Progress on stderr at most once a second; ETA once the rate is known.
class Progress {
 public:
  Progress(int64_t total, bool enabled)
      : total_(total), enabled_(enabled), t0_(std::chrono::steady_clock::now()) {}
  void update(int64_t frames, size_t samples, bool force = false) {
    // One line rewritten in place on a terminal; a line a second in a log.
    static const bool tty = isatty(fileno(stderr));
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_ < std::chrono::seconds(1)) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - t0_).count();
    std::fprintf(stderr, "%sprocess: %lld/%lld frames, %zu samples, %.0f s", tty ? "\r\33[K" : "",
                 static_cast<long long>(frames), static_cast<long long>(total_), samples, el);
    if (total_ > 0 && frames > 0 && frames < total_)
      std::fprintf(stderr, " (about %.0f s to go)", el * (total_ - frames) / frames);
    if (!tty) std::fprintf(stderr, "\n");
  }

 private:
  int64_t total_;
  bool enabled_;
  std::chrono::steady_clock::time_point t0_, last_{};
};

// --mattress-field as MattressReferenceOptions::field_order; "auto" is `when_auto`.
int mattress_field_order(const PipelineOptions& a, int when_auto) {
  return a.mattress_field == "auto" ? when_auto : std::stoi(a.mattress_field);
}

HeightfieldOptions heightfield_options(const PipelineOptions& a) {
  HeightfieldOptions ho;
  ho.cell_m = a.cell_mm / 1000;
  ho.mattress_reference = !a.no_mattress;
  ho.mattress.field_order = mattress_field_order(a, -1);
  return ho;
}

Curve run_heightfield(FrameSource& source, const Rig& rig, const Roi& roi, const PipelineOptions& a,
                      const fs::path& out) {
  HeightfieldStage stage(source.cameras(), rig, roi, a, out.string());
  Progress progress(source.size_hint(), a.progress);
  int64_t frames = 0, samples = 0;
  while (auto f = source.next()) {
    samples += static_cast<int64_t>(stage.push(*f).size());
    progress.update(++frames, samples);
  }
  stage.finish();
  progress.update(frames, samples, true);
  Curve c;
  c.samples = stage.samples();
  c.warnings = stage.warnings();
  c.cameras_used = stage.cameras_used();
  c.coverage_sum = stage.mean_coverage() * c.samples.size();
  c.regions = stage.regions();
  return c;
}

// Frame sets are reconstructed on `jobs` threads, results kept in order.
Curve run_poisson(FrameSource& source, const Rig& rig, const Roi& roi, const PipelineOptions& a,
                  const fs::path& out) {
  PoissonVolumeOptions po = a.poisson;
  po.mattress_reference = !a.no_mattress;
  // poisson reconstructs its samples independently (in parallel), with no
  // history to choose a field from: "auto" is the offset and radial term there.
  po.mattress.field_order = mattress_field_order(a, 0);
  po.points.max_step_m = a.max_step_mm / 1000;
  const PoissonVolume pv(source.cameras(), rig, roi, po);
  std::vector<std::string> names;
  for (const auto& c : source.cameras()) names.push_back(c.name);
  FrameSync sync(static_cast<int>(names.size()), names, po.max_gap_s);
  const int jobs = a.jobs > 0 ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
  Curve c;
  std::deque<std::pair<int64_t, std::future<PoissonSample>>> running;
  int64_t next_index = 0;
  std::string first_error;
  auto collect = [&] {
    auto [n, fut] = std::move(running.front());
    running.pop_front();
    try {
      PoissonSample r = fut.get();
      if (std::getenv("BREATHCAM_POISSON_TIMINGS"))
        std::fprintf(stderr,
                     "sample %lld: %d points; points %.3f s, outliers %.3f, normals %.3f, poisson "
                     "%.3f, closing %.3f\n",
                     static_cast<long long>(n), r.points_in, r.seconds.points, r.seconds.outliers,
                     r.seconds.normals, r.seconds.poisson, r.seconds.closing);
      if (n == a.save_frame) save_frame(out, n, r.cloud, r.mesh);
      c.samples.push_back(r.sample);
    } catch (const Error& e) {
      ++c.dropped;
      if (first_error.empty()) first_error = e.what();
    }
  };
  auto submit = [&](FrameSet set) {
    while (static_cast<int>(running.size()) >= jobs) collect();
    running.emplace_back(next_index++,
                         std::async(std::launch::async, [&pv, jobs, set = std::move(set)] {
                           // Parallel over samples: Open3D's own loops get the cores left.
                           set_surface_threads_for_this_thread(jobs > 1 ? 1 : 0);
                           return pv.compute(set);
                         }));
  };
  Progress progress(source.size_hint(), a.progress);
  int64_t frames = 0;
  while (auto f = source.next()) {
    for (auto& set : sync.push(std::make_shared<const Frame>(std::move(*f))))
      submit(std::move(set));
    progress.update(++frames, c.samples.size());
  }
  for (auto& set : sync.finish()) submit(std::move(set));
  while (!running.empty()) collect();
  progress.update(frames, c.samples.size(), true);
  c.warnings = sync.warnings();
  if (c.dropped > 0)
    c.warnings.push_back(std::to_string(c.dropped) +
                         " samples dropped, the first because: " + first_error);
  c.cameras_used = sync.cameras_used();
  return c;
}

}  // namespace

std::string roi_flag(const Roi& r) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.3f,%.3f,%.3f,%.3f,%.3f,%.3f", r.min.x(), r.min.y(), r.min.z(),
                r.max.x(), r.max.y(), r.max.z());
  return buf;
}

Roi parse_roi_flag(const std::vector<double>& v) {
  if (v.size() != 6)
    throw Error("--roi: give six numbers xmin,ymin,zmin,xmax,ymax,zmax (metres, world frame)");
  const Roi roi{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
  if (!(roi.min.array() < roi.max.array()).all())
    throw Error("--roi: min must be below max on every axis");
  return roi;
}

SourceFactory session_depth_frames(const Session& session) {
  return [&session] {
    SessionSourceOptions so;
    so.load_ir = false;
    return open_session_source(session, so);
  };
}

HeightfieldStage::HeightfieldStage(const std::vector<CameraInfo>& cameras, const Rig& rig,
                                   const Roi& roi, const PipelineOptions& a,
                                   const std::string& out_dir)
    : volume_(std::make_unique<HeightfieldVolume>(cameras, rig, roi, heightfield_options(a))),
      regions_(a.regions.enabled ? std::make_unique<TorsoRegionRecorder>(a.regions) : nullptr),
      min_coverage_(a.min_coverage) {
  volume_->set_observer([this, save = a.save_frame, out = fs::path(out_dir)](
                            const VolumeSample& s, const HeightGrid& grid, double coverage) {
    if (index_++ == save) save_frame(out, save, height_grid_points(grid), height_grid_mesh(grid));
    if (coverage < min_coverage_) {
      ++dropped_;
      return;
    }
    coverage_sum_ += coverage;
    if (regions_) regions_->add(s.t_s, grid);
    samples_.push_back(s);
    fresh_.push_back(s);
  });
}

HeightfieldStage::~HeightfieldStage() = default;

std::vector<VolumeSample> HeightfieldStage::push(const Frame& frame) {
  fresh_.clear();
  volume_->push(frame);  // samples arrive through the observer
  return fresh_;
}

std::vector<VolumeSample> HeightfieldStage::finish() {
  fresh_.clear();
  volume_->finish();
  return fresh_;
}

std::vector<std::string> HeightfieldStage::warnings() const {
  std::vector<std::string> w = volume_->warnings();
  if (dropped_ > 0)
    w.push_back(std::to_string(dropped_) + " samples dropped: cameras saw less than " +
                std::to_string(static_cast<int>(min_coverage_ * 100)) + " % of the ROI");
  return w;
}

std::vector<std::string> HeightfieldStage::cameras_used() const {
  return volume_->cameras_used();
}

std::vector<std::string> HeightfieldStage::cameras_stopped() const {
  return volume_->cameras_stopped();
}

std::vector<RegionVolumes> HeightfieldStage::take_regions() {
  const std::vector<RegionVolumes>* all = regions_ ? regions_->decided_samples() : nullptr;
  if (!all || all->size() <= regions_taken_) return {};
  std::vector<RegionVolumes> out(all->begin() + static_cast<std::ptrdiff_t>(regions_taken_),
                                 all->end());
  regions_taken_ = all->size();
  return out;
}

TorsoRegionCurves HeightfieldStage::regions() {
  if (!regions_) {
    TorsoRegionCurves none;
    none.failed = "off (--no-regions)";
    return none;
  }
  return regions_->finish();
}

double HeightfieldStage::mean_coverage() const {
  return samples_.empty() ? 0.0 : coverage_sum_ / samples_.size();
}

PipelineResult run_pipeline(const SourceFactory& make_source, const Rig& rig,
                            std::optional<Roi> given_roi, const PipelineOptions& a,
                            const std::string& label, const std::string& out_dir) {
  const auto t_start = std::chrono::steady_clock::now();
  PipelineResult res;
  if (given_roi) {
    res.roi = *given_roi;
  } else {
    if (a.progress)
      std::fprintf(stderr,
                   "%s: no ROI given: looking for the breathing torso in the first %.0f s…\n",
                   label.c_str(), AutoRoiOptions{}.seconds);
    auto src = make_source();
    const AutoRoi found = find_breathing_roi(*src, rig);
    res.roi = found.roi;
    res.roi_from = "automatic: " + std::to_string(found.moving_cells) +
                   " cm² moving with the breathing in " +
                   std::to_string(static_cast<int>(found.seconds_used)) + " s";
  }
  const Roi& roi = res.roi;
  auto source = make_source();
  const Curve c = a.method == "poisson" ? run_poisson(*source, rig, roi, a, out_dir)
                                        : run_heightfield(*source, rig, roi, a, out_dir);
  if (a.progress && isatty(fileno(stderr))) std::fprintf(stderr, "\n");
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  if (c.samples.empty())
    throw Error(
        label + ": no volume sample: the ROI " + roi_flag(roi) +
        " is empty, outside every camera's view, or the depth frames hold no measurements there" +
        (c.warnings.empty() ? std::string() : " (" + c.warnings.back() + ")"));
  res.curve = c.samples;
  res.warnings = c.warnings;
  res.cameras_used = c.cameras_used;
  res.coverage = c.coverage_sum / c.samples.size();
  res.regions = c.regions;
  if (a.method == "poisson") res.regions.failed = "the poisson method gives no regions";
  res.breaths = analyse_breaths(res.curve, a.breath);
  add_breath_details(res);
  return res;
}

RegionalCurves regional_curves(const std::vector<RegionVolumes>& samples) {
  RegionalCurves rc;
  for (const RegionVolumes& v : samples) {
    rc.thorax_ml.push_back(v.thorax_ml), rc.abdomen_ml.push_back(v.abdomen_ml);
    rc.left_ml.push_back(v.left_ml), rc.right_ml.push_back(v.right_ml);
  }
  return rc;
}

RegionalCurves regional_curves(const TorsoRegionCurves& regions) {
  return regional_curves(regions.samples);
}

RegionalCurves read_regional_curves(const std::string& path, std::vector<std::string>& notes) {
  RegionalCurves c;
  for (CsvColumn& col :
       read_volume_columns(path, {"thorax_ml", "abdomen_ml", "left_ml", "right_ml"}))
    (col.name == "thorax_ml"    ? c.thorax_ml
     : col.name == "abdomen_ml" ? c.abdomen_ml
     : col.name == "left_ml"    ? c.left_ml
                                : c.right_ml) = std::move(col.values);
  // A column without its partner is ignored, as spec §5 has readers do with
  // columns they cannot use, but said.
  if (c.left_ml.empty() != c.right_ml.empty()) {
    notes.push_back(path + " has only one of left_ml and right_ml: no left/right figures");
    c.left_ml.clear(), c.right_ml.clear();
  }
  if (c.thorax_ml.empty() != c.abdomen_ml.empty()) {
    notes.push_back(path + " has only one of thorax_ml and abdomen_ml: no regional figures");
    c = {};
  }
  return c;
}

void add_breath_details(PipelineResult& res) {
  res.flows = tidal_flow_parameters(res.curve, res.breaths.breaths);
  if (!res.regions.failed.empty()) return;
  res.regional = analyse_regions(res.curve, regional_curves(res.regions), res.breaths);
}

namespace {
// volume.csv's regional columns (none without regions).
std::vector<CsvColumn> region_columns(const RegionalCurves& c) {
  if (c.thorax_ml.empty()) return {};
  return {{"thorax_ml", c.thorax_ml},
          {"abdomen_ml", c.abdomen_ml},
          {"left_ml", c.left_ml},
          {"right_ml", c.right_ml}};
}
}  // namespace

ReportContext write_pipeline_outputs(const std::string& out_dir, const std::string& label,
                                     const PipelineOptions& a, const PipelineResult& r) {
  const fs::path out(out_dir);
  fs::create_directories(out);
  const RegionalCurves rcurves = regional_curves(r.regions);  // empty without regions
  write_volume_csv((out / "volume.csv").string(), r.curve, region_columns(rcurves));
  write_roi((out / "roi.json").string(), r.roi);
  ReportContext rc;
  rc.session = label;
  rc.method = a.method;
  rc.cameras_used = r.cameras_used;
  rc.duration_s = r.curve.back().t_s - r.curve.front().t_s;
  rc.volume_rate_hz = rate_hz(r.curve);
  rc.warnings = r.warnings;
  rc.flows = r.flows;
  if (r.regional) {
    ReportContext::Regions g;
    g.geometry = true;
    const TorsoAxes& ax = r.regions.axes;
    g.centre[0] = ax.centre.x(), g.centre[1] = ax.centre.y();
    g.head[0] = ax.head.x(), g.head[1] = ax.head.y();
    g.line_m = r.regions.split.line_m;
    g.line_from = r.regions.split.from;
    g.analysis = *r.regional;
    rc.regions = g;
  }
  write_report_json((out / "report.json").string(), rc, r.breaths);
  PlotRegions plot_regions;
  if (r.regional) plot_regions = {&rcurves, &*r.regional};
  write_volume_plot_svg((out / "volume.svg").string(), r.curve, r.breaths,
                        fs::path(label).filename().string() + " — " + a.method, plot_regions);
  return rc;
}

void print_pipeline_summary(const PipelineOptions& a, const PipelineResult& r) {
  const auto& curve = r.curve;
  std::printf("%zu volume samples over %.1f s (%.1f Hz), cameras used: ", curve.size(),
              curve.back().t_s - curve.front().t_s, rate_hz(curve));
  for (const auto& name : r.cameras_used) std::printf("%s ", name.c_str());
  std::printf("\n");
  if (a.method == "heightfield")
    std::printf("ROI seen: %.0f %% of its cells on average; ", 100 * r.coverage);
  std::printf("method %s: processed in %.1f s (%.2f ms a sample)\n", a.method.c_str(), r.seconds,
              1000 * r.seconds / curve.size());
  if (r.regions.failed.empty()) {
    const TorsoAxes& ax = r.regions.axes;
    const Eigen::Vector2d line = ax.centre + r.regions.split.line_m * ax.head;
    std::printf(
        "regions: torso centre (%.3f, %.3f) m, head towards (%.2f, %.2f); thorax–abdomen line "
        "%+.3f m along the body (at %.3f, %.3f), from the %s\n",
        ax.centre.x(), ax.centre.y(), ax.head.x(), ax.head.y(), r.regions.split.line_m, line.x(),
        line.y(), r.regions.split.from.c_str());
  }
  print_tidal_flow_summary(r.flows);
  if (r.regional) print_regional_summary(*r.regional);
  print_breath_summary(r.breaths, r.warnings);
}

void add_breath_fit_flags(CLI::App* cmd, BreathFitOptions& o, const std::string& flow_default) {
  o.flow = parse_flow_profile(flow_default);
  cmd->add_option_function<std::string>(
         "--inspiratory-flow", [&o](const std::string& v) { o.flow = parse_flow_profile(v); },
         "The inspiratory flow profile of the breath fit: auto (fitted; a warning when the "
         "curve does not settle it and Vt depends on it), constant (volume control), "
         "decelerating (pressure control), sinusoidal (spontaneous)")
      ->default_str(flow_default)
      ->check(CLI::IsMember({"auto", "constant", "decelerating", "sinusoidal"}));
  cmd->add_flag_callback(
      "--no-breath-fit", [&o] { o.enabled = false; },
      "Each breath's volumes and times from local fits around its extrema only, not from the "
      "least-squares fit of the whole breath (docs/breath.md)");
  cmd->add_flag_callback(
      "--no-bias-correction", [&o] { o.bias_draws = 0; },
      "Keep the breath fit's figures as fitted: with --inspiratory-flow constant or sinusoidal "
      "and breaths under 6 noise σ, its own bias is otherwise measured on the fitted model by a "
      "parametric bootstrap and taken off (docs/breath.md)");
}

void add_pipeline_flags(CLI::App* cmd, PipelineOptions& o, bool with_method) {
  add_breath_fit_flags(cmd, o.breath.fit, "auto");
  if (with_method)
    cmd->add_option("--method", o.method, "Volume method")
        ->capture_default_str()
        ->check(CLI::IsMember({"heightfield", "poisson"}));
  cmd->add_option("--save-frame", o.save_frame,
                  "Also write sample N's (0-based) fused point cloud and surface mesh as PLY");
  cmd->add_option("--jobs", o.jobs, "poisson: samples reconstructed in parallel (0: one a core)")
      ->capture_default_str();
  PoissonVolumeOptions& po = o.poisson;
  cmd->add_option("--sor-neighbours", po.outliers.neighbours, "poisson: outlier removal k")
      ->capture_default_str();
  cmd->add_option("--sor-std-ratio", po.outliers.std_ratio,
                  "poisson: outlier removal threshold, in standard deviations")
      ->capture_default_str();
  cmd->add_option("--normal-neighbours", po.normals.neighbours, "poisson: normal plane fit k")
      ->capture_default_str();
  cmd->add_option("--orient-neighbours", po.normals.orient_neighbours,
                  "poisson: k of the minimum-spanning-tree orientation graph")
      ->capture_default_str();
  cmd->add_option("--poisson-depth", po.poisson.depth, "poisson: octree depth")
      ->capture_default_str()
      ->check(CLI::Range(1, 12));
  cmd->add_option("--poisson-scale", po.poisson.scale,
                  "poisson: reconstruction cube / bounding cube")
      ->capture_default_str();
  cmd->add_option("--trim-spacings", po.poisson.trim_spacings,
                  "poisson: drop mesh vertices farther than this many point spacings from the data")
      ->capture_default_str();
  cmd->add_option("--density-quantile", po.poisson.density_quantile,
                  "poisson: also drop vertices below this quantile of Poisson density")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.99));
  cmd->add_option("--max-step-mm", o.max_step_mm,
                  "poisson: drop pixels at depth steps larger than this (flying pixels)")
      ->capture_default_str();
  cmd->add_option("--cell-mm", o.cell_mm, "heightfield: grid cell, mm")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 20.0));
  cmd->add_flag("--no-mattress-reference", o.no_mattress,
                "heightfield: do not cancel the cameras' common depth shifts with the mattress");
  cmd->add_option("--mattress-field", o.mattress_field,
                  "The mattress reference's model of each frame's common depth error: auto "
                  "(the data choose), 0 offset + radial term, 1 and a tilt, 2 quadratic, 3 cubic "
                  "(docs/volume.md)")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "0", "1", "2", "3"}));
  cmd->add_flag(
      "--no-regions", [&o](int64_t) { o.regions.enabled = false; },
      "heightfield: no regional curves (thorax/abdomen, left/right)");
  cmd->add_option_function<std::vector<double>>(
         "--head-toward",
         [&o](const std::vector<double>& v) {
           const Eigen::Vector2d d(v[0], v[1]);
           if (!(d.norm() > 0)) throw CLI::ValidationError("--head-toward", "a zero direction");
           o.regions.axes.head_toward = d.normalized();
         },
         "heightfield: the direction (world x,y) the patient's head lies towards, to tell the "
         "torso's ends apart (default 1,0)")
      ->expected(2)
      ->delimiter(',');
  cmd->add_option("--region-split-s", o.regions.split_seconds,
                  "heightfield: the thorax–abdomen line is found from this much of the start; "
                  "the live monitor's regional figures begin after it")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 3600.0));
  cmd->add_option_function<double>(
      "--thorax-abdomen-line", [&o](double m) { o.regions.split.line_m = m; },
      "heightfield: the thorax–abdomen line, m along the body (towards the head) from the "
      "torso's centre (default: found from the motion)");
  cmd->add_option("--min-coverage", o.min_coverage,
                  "Drop samples where cameras saw less of the ROI than this")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
}

}  // namespace breathcam::app
