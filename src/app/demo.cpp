// breathcam demo: the paper's Table 1 protocol simulated in memory, calibrated,
// processed, and compared with the reference and with the paper's Table 2.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <future>
#include <mutex>
#include <thread>

#include "app/commands.h"
#include "app/pipeline.h"
#include "app/table2.h"
#include "calib/calibrate.h"
#include "io/camera_file.h"
#include "io/error.h"
#include "sim/presets.h"
#include "sim/simulation.h"

namespace fs = std::filesystem;

namespace breathcam::app {

namespace {

struct DemoArgs {
  bool full = false;
  uint64_t seed = 1;
  std::string out = "breathcam-demo";
  int threads = 0;
  double poisson_seconds = 6;
  std::vector<int> poisson_experiments = {7, 14};  // 30 and 50 /min: several breaths in 6 s
  BreathFitOptions fit;  // --inspiratory-flow: constant, the paper's volume control
};

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

sim::Preset preset(double fps, double duration, uint64_t seed, std::vector<int> experiments = {}) {
  sim::PresetOptions o;
  o.fps = fps;
  o.duration_s = duration;
  o.seed = seed;
  o.experiments = std::move(experiments);
  return sim::make_preset("paper-table1", o);
}

// Processes the preset's breathing sessions (sessions[1…]) on `threads`
// workers; each worker runs one session at a time (heightfield is one core).
std::vector<Row> run_stage(const std::string& stage, const sim::Preset& p, const Rig& rig,
                           PipelineOptions po, std::vector<std::optional<Roi>>& rois,
                           bool find_rois, int threads, const fs::path& out) {
  const size_t n = p.sessions.size() - 1;
  std::vector<Row> rows(n);
  std::atomic<size_t> next{0}, done{0};
  std::mutex print;
  po.progress = false;
  auto worker = [&] {
    for (size_t k; (k = next++) < n;) {
      const sim::NamedSession& ns = p.sessions[k + 1];
      Row& row = rows[k];
      row.name = ns.name;
      row.reference = ns.reference;
      if (row.reference) row.paper = paper_row_for(row.name, *row.reference);
      try {
        const sim::SimulatedSession s(ns.spec);
        auto make_source = [&s] { return s.frame_source(); };
        const PipelineResult r = run_pipeline(make_source, rig, find_rois ? std::nullopt : rois[k],
                                              po, ns.name, (out / ns.name).string());
        write_pipeline_outputs((out / ns.name).string(), ns.name, po, r);
        if (find_rois || !rois[k]) rois[k] = r.roi;  // found here: later stages reuse it
        row.result = r.breaths;
      } catch (const std::exception& e) {
        row.error = e.what();
      }
      std::lock_guard<std::mutex> lock(print);
      std::fprintf(stderr, "demo: %s: %zu/%zu %s%s\n", stage.c_str(), ++done, n, ns.name.c_str(),
                   row.result ? "" : (" FAILED: " + row.error).c_str());
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  return rows;
}

void run(const DemoArgs& a) {
  const auto t_all = std::chrono::steady_clock::now();
  const int threads = a.threads > 0 ? a.threads : std::max(1u, std::thread::hardware_concurrency());
  const fs::path out(a.out);
  fs::create_directories(out);
  std::printf(
      "breathcam demo: the paper's Table 1 protocol (14 ventilator settings, 60 s each) on a "
      "simulated infant manikin,\ntwo Kinect v2 cameras at 45°, 1 m, default sensor model, seed "
      "%llu. Everything runs in memory; nothing reads the simulator's truth.\n",
      static_cast<unsigned long long>(a.seed));
  static const char* const flows[] = {"auto (fitted)", "constant (volume control)",
                                      "decelerating (pressure control)", "sinusoidal"};
  std::printf("Breaths: %s; inspiratory flow %s.\n",
              a.fit.enabled ? "whole-breath least-squares fit" : "local extremum fits",
              flows[static_cast<int>(a.fit.flow)]);

  // 1. Calibration from the simulated board session.
  auto t0 = std::chrono::steady_clock::now();
  const sim::Preset p30 = preset(30, 60, a.seed);
  const sim::SimulatedSession calib(p30.sessions[0].spec);
  auto calib_source = calib.frame_source();
  const CalibrationResult cal = calibrate(*calib_source, p30.board, {});
  write_rig((out / "rig.json").string(), cal.rig);
  std::printf("\n1. calibrated from the board session in %.1f s:", since(t0));
  for (const CameraCalibration& c : cal.cameras)
    std::printf("  %s %d corners, residual %.2f mm;", c.name.c_str(), c.corners, c.residual_mm);
  std::printf("\n");

  // 2. heightfield at the paper's 7 fps, ROI found automatically in each recording.
  t0 = std::chrono::steady_clock::now();
  const sim::Preset p7 = preset(7, 60, a.seed);
  std::vector<std::optional<Roi>> rois(p7.sessions.size() - 1);
  PipelineOptions hf;
  hf.breath.fit = a.fit;
  const auto rows7 = run_stage("heightfield 7 fps", p7, cal.rig, hf, rois, true, threads,
                               out / "heightfield-7fps");
  const double s7 = since(t0);
  Rmsd o7, paper;
  print_table("2. heightfield at 7 fps (the paper's rate), ROI found automatically (" +
                  num("%.0f", s7) + " s)",
              rows7, o7, paper);
  std::fflush(stdout);

  // 3. heightfield at 30 fps: the same bed, rig and manikin, so each experiment's ROI from
  // step 2 is reused (as a person reuses roi.json) instead of searched for again.
  t0 = std::chrono::steady_clock::now();
  const auto rows30 = run_stage("heightfield 30 fps", p30, cal.rig, hf, rois, false, threads,
                                out / "heightfield-30fps");
  const double s30 = since(t0);
  Rmsd o30, paper30;
  print_table(
      "3. heightfield at 30 fps, each experiment's ROI from step 2 (" + num("%.0f", s30) + " s)",
      rows30, o30, paper30);
  std::fflush(stdout);

  // 4. poisson, 7 fps: a subset by default.
  t0 = std::chrono::steady_clock::now();
  const std::vector<int> pe = a.full
                                  ? std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14}
                                  : a.poisson_experiments;
  const double pdur = a.full ? 60 : a.poisson_seconds;
  const sim::Preset pp = preset(7, pdur, a.seed, pe);
  std::vector<std::optional<Roi>> prois;
  for (int e : pe) prois.push_back(rois[e - 1]);
  PipelineOptions po;
  po.breath.fit = a.fit;
  po.method = "poisson";
  po.jobs = threads;
  const auto rowsp =
      run_stage("poisson 7 fps", pp, cal.rig, po, prois, false, 1, out / "poisson-7fps");
  const double sp = since(t0);
  Rmsd op, paperp;
  std::string label = "4. poisson (the paper's method) at 7 fps, ";
  label += a.full ? "all 14 experiments, 60 s each"
                  : "SUBSET: " + std::to_string(pe.size()) + " experiments, " + num("%.0f", pdur) +
                        " s each (demo --full: all, 60 s)";
  print_table(label + " (" + num("%.0f", sp) + " s)", rowsp, op, paperp);
  std::fflush(stdout);

  auto cell = [](const std::optional<double>& v, const char* f) {
    return v ? num(f, *v) : std::string("n/a");
  };
  std::printf(
      "\nSummary (RMSD against the ventilator setting; paper: its Table 2 over the same "
      "experiments)\n");
  std::printf("%-40s %10s %10s %10s %12s\n", "", "Vt mL", "RR /min", "IT s", "worst Vt mL");
  auto line = [&](const std::string& name, const Rmsd& r) {
    std::printf(
        "%-40s %10s %10s %10s %12s\n", name.c_str(), cell(r.get(r.vt, r.n_vt), "%.2f").c_str(),
        cell(r.get(r.rr, r.n_rr), "%.2f").c_str(), cell(r.get(r.it, r.n_it), "%.3f").c_str(),
        r.n_vt ? num("%+.2f", r.worst_vt).c_str() : "n/a");
  };
  line("paper (Table 2, 14 experiments)", paper);
  line("breathcam heightfield 30 fps", o30);
  line("breathcam heightfield 7 fps", o7);
  line(a.full ? "breathcam poisson 7 fps" : "breathcam poisson 7 fps (subset)", op);
  std::printf(
      "\ntime: heightfield 7 fps (with the ROI search) %.0f s, heightfield 30 fps %.0f s, poisson "
      "%.0f s; total %.0f s on %d threads\n",
      s7, s30, sp, since(t_all), threads);
  std::printf("outputs (report.json, volume.csv, volume.svg per experiment): %s/\n",
              out.string().c_str());
}

}  // namespace

void add_demo_command(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "Simulate the paper's protocol in memory, calibrate, process, compare with Table 2");
  cmd->add_flag("--full", args->full, "poisson on all 14 experiments, 60 s each (slow)");
  // The paper's ventilator ran in volume control, as the simulated one does:
  // the flow profile a user of that ventilator knows and can give.
  add_breath_fit_flags(cmd, args->fit, "constant");
  cmd->add_option("--seed", args->seed, "Simulation seed")->capture_default_str();
  cmd->add_option("-o,--out", args->out, "Output folder")->capture_default_str();
  cmd->add_option("--threads", args->threads, "Worker threads (0: one a core)")
      ->capture_default_str();
  cmd->add_option("--poisson-seconds", args->poisson_seconds,
                  "poisson subset: length of each recording, s")
      ->capture_default_str();
  cmd->add_option("--poisson-experiments", args->poisson_experiments,
                  "poisson subset: which experiments (1-14)")
      ->capture_default_str()
      ->check(CLI::Range(1, 14));
  cmd->callback([args] { run(*args); });
}

}  // namespace breathcam::app
