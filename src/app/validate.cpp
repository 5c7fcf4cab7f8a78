// breathcam validate DIR: calibrate (when DIR has calib/ and board.json),
// process every session with a reference.json, and compare with the reference
// and with the paper's own Table 2.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "app/frame_input.h"
#include "app/paper_table2.h"
#include "app/pipeline.h"
#include "app/regions_table.h"
#include "app/table2.h"
#include "calib/calibrate.h"
#include "io/board_file.h"
#include "io/camera_file.h"
#include "io/error.h"
#include "io/session.h"
#include "io/text_file.h"

namespace fs = std::filesystem;

namespace breathcam::app {

namespace {

struct ValidateArgs {
  std::string dir, out, rig;
  std::string method = "heightfield";
  std::string methods;
  PipelineOptions pipeline;
};

Rig calibrate_dir(const std::string& dir, const std::string& out) {
  const Board board = read_board((fs::path(dir) / "board.json").string());
  const FrameInput calib =
      open_frame_input({(fs::path(dir) / "calib").string()}, {}, "validate", {true, true});
  auto source = open_frames(calib);
  std::fprintf(stderr, "validate: calibrating from %s/calib…\n", dir.c_str());
  const CalibrationResult r = calibrate(*source, board, {});
  write_rig(out, r.rig);
  for (const CameraCalibration& c : r.cameras)
    std::printf("calibrated %s: %d corners, residual %.2f mm\n", c.name.c_str(), c.corners,
                c.residual_mm);
  return r.rig;
}

void run(const ValidateArgs& a) {
  const fs::path dir(a.dir);
  if (!fs::is_directory(dir)) throw Error(a.dir + ": not a folder");
  const fs::path out = a.out.empty() ? dir / "validation" : fs::path(a.out);
  fs::create_directories(out);
  Rig rig;
  if (!a.rig.empty()) {
    rig = read_rig(a.rig);
  } else if (is_frame_input_dir((dir / "calib").string()) && fs::exists(dir / "board.json")) {
    rig = calibrate_dir(a.dir, (out / "rig.json").string());
  } else {
    throw Error(
        a.dir +
        ": no calib/ (a session or recordings) with board.json to calibrate from; give --rig");
  }
  std::vector<std::string> methods = {a.method};
  if (a.methods == "all") methods = {"heightfield", "poisson"};

  std::vector<fs::path> sessions;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && fs::exists(e.path() / "reference.json")) sessions.push_back(e.path());
  std::sort(sessions.begin(), sessions.end());
  if (sessions.empty()) throw Error(a.dir + ": no session with a reference.json");

  nlohmann::ordered_json vj;
  vj["format"] = "breathcam-validation";
  vj["version"] = 1;
  vj["dir"] = a.dir;
  vj["methods"] = methods;
  vj["sessions"] = nlohmann::ordered_json::array();
  std::string csv =
      "session,method,ref_vt_ml,ref_rr_bpm,ref_it_s,vt_ml,vt_sd_ml,rr_bpm,rr_sd_bpm,it_s,it_sd_s,"
      "te_s,ie_ratio,minute_volume_l_min,rr_source,quality,breaths,paper_vt_ml,paper_rr_bpm,"
      "paper_it_s,thorax_share_pct,left_share_pct,taa_deg,abdomen_lag_deg,paradoxical_breaths,"
      "true_thorax_share_pct,true_left_share_pct,true_taa_deg,true_abdomen_lag_deg,error\n";
  auto opt = [](const std::optional<double>& v) {
    return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
  };
  auto csvnum = [](const std::optional<double>& v) { return v ? num("%.6g", *v) : std::string(); };
  nlohmann::ordered_json rmsd_json;
  for (const std::string& method : methods) {
    PipelineOptions po = a.pipeline;
    po.method = method;
    std::vector<Row> rows;
    std::vector<RegionsRow> region_rows;
    for (size_t k = 0; k < sessions.size(); ++k) {
      Row row;
      row.name = sessions[k].filename().string();
      RegionsRow region_row;
      region_row.name = row.name;
      std::fprintf(stderr, "validate: %s %zu/%zu: %s\n", method.c_str(), k + 1, sessions.size(),
                   row.name.c_str());
      try {
        // A session folder, or a folder of recordings with its reference.json.
        const FrameInput in = open_frame_input({sessions[k].string()}, {}, "validate");
        row.reference = in.reference;
        if (row.reference) row.paper = paper_row_for(row.name, *row.reference);
        const fs::path sout = out / method / row.name;
        const PipelineResult r = run_pipeline([&in] { return open_frames(in); }, rig,
                                              in.session ? in.session->roi : std::nullopt, po,
                                              sessions[k].string(), sout.string());
        write_pipeline_outputs(sout.string(), sessions[k].string(), po, r);
        row.result = r.breaths;
        region_row.measured = r.regional;
        // The simulator's true regional curves, analysed the same way (only
        // validation reads truth/; processing never does).
        if (r.regional)
          region_row.truth =
              regional_figures_of_csv((sessions[k] / "truth" / "volume.csv").string());
      } catch (const std::exception& e) {
        row.error = e.what();
        if (!row.reference) {  // the reference itself is bad: read it for the message
          try {
            read_reference((sessions[k] / "reference.json").string());
          } catch (const std::exception& re) {
            row.error = re.what();
          }
        }
        std::fprintf(stderr, "validate: %s failed: %s\n", row.name.c_str(), row.error.c_str());
      }
      rows.push_back(row);
      region_rows.push_back(region_row);
    }
    Rmsd ours, paper;
    print_table(method, rows, ours, paper);
    print_regions_table(method, region_rows);
    rmsd_json[method] = {{"vt_ml", opt(ours.get(ours.vt, ours.n_vt))},
                         {"rr_bpm", opt(ours.get(ours.rr, ours.n_rr))},
                         {"it_s", opt(ours.get(ours.it, ours.n_it))},
                         {"worst_vt_error_ml", ours.n_vt ? nlohmann::ordered_json(ours.worst_vt)
                                                         : nlohmann::ordered_json(nullptr)}};
    rmsd_json["paper"] = {{"vt_ml", opt(paper.get(paper.vt, paper.n_vt))},
                          {"rr_bpm", opt(paper.get(paper.rr, paper.n_rr))},
                          {"it_s", opt(paper.get(paper.it, paper.n_it))}};
    for (size_t k = 0; k < rows.size(); ++k) {
      const Row& r = rows[k];
      const RegionsRow& g = region_rows[k];
      nlohmann::ordered_json j;
      j["session"] = r.name;
      j["method"] = method;
      if (r.reference)
        j["reference"] = {{"vt_ml", r.reference->vt_ml},
                          {"rr_bpm", r.reference->rr_bpm},
                          {"it_s", r.reference->it_s}};
      else
        j["reference"] = nullptr;
      if (r.result) {
        j["result"] = {{"vt_ml", opt(r.result->vt_ml)},
                       {"vt_sd_ml", opt(r.result->vt_sd_ml)},
                       {"rr_bpm", opt(r.result->rr_bpm)},
                       {"rr_sd_bpm", opt(r.result->rr_sd_bpm)},
                       {"it_s", opt(r.result->it_s)},
                       {"it_sd_s", opt(r.result->it_sd_s)},
                       {"te_s", opt(r.result->te_s)},
                       {"ie_ratio", opt(r.result->ie_ratio)},
                       {"minute_volume_l_min", opt(r.result->minute_volume_l_min)},
                       {"rr_source", r.result->rr_source},
                       {"quality", r.result->quality},
                       {"breaths", r.result->breaths.size()},
                       {"warnings", r.result->warnings}};
        j["error"] = nullptr;
      } else {
        j["result"] = nullptr;
        j["error"] = r.error;
      }
      if (r.paper)
        j["paper"] = {{"vt_ml", r.paper->paper_vt_ml},   {"vt_sd_ml", r.paper->paper_vt_sd_ml},
                      {"rr_bpm", r.paper->paper_rr_bpm}, {"rr_sd_bpm", r.paper->paper_rr_sd_bpm},
                      {"it_s", r.paper->paper_it_s},     {"it_sd_s", r.paper->paper_it_sd_s}};
      auto regions_json = [&](const RegionalSummary& s) {
        return nlohmann::ordered_json{{"thorax_share_pct", opt(s.thorax_share_pct)},
                                      {"left_share_pct", opt(s.left_share_pct)},
                                      {"taa_deg", opt(s.taa_deg)},
                                      {"abdomen_lag_deg", opt(s.abdomen_lag_deg)},
                                      {"synchronous_breaths", s.synchronous},
                                      {"asynchronous_breaths", s.asynchronous},
                                      {"paradoxical_breaths", s.paradoxical}};
      };
      if (g.measured) {
        j["regions"] = regions_json(*g.measured);
        j["regions"]["truth"] = g.truth ? regions_json(*g.truth) : nlohmann::ordered_json(nullptr);
      }
      vj["sessions"].push_back(j);
      std::string err = r.error;
      std::replace(err.begin(), err.end(), ',', ';');
      std::replace(err.begin(), err.end(), '\n', ' ');
      csv +=
          r.name + "," + method + "," +
          (r.reference ? num("%.6g", r.reference->vt_ml) + "," + num("%.6g", r.reference->rr_bpm) +
                             "," + num("%.6g", r.reference->it_s)
                       : std::string(",,")) +
          "," +
          (r.result
               ? csvnum(r.result->vt_ml) + "," + csvnum(r.result->vt_sd_ml) + "," +
                     csvnum(r.result->rr_bpm) + "," + csvnum(r.result->rr_sd_bpm) + "," +
                     csvnum(r.result->it_s) + "," + csvnum(r.result->it_sd_s) + "," +
                     csvnum(r.result->te_s) + "," + csvnum(r.result->ie_ratio) + "," +
                     csvnum(r.result->minute_volume_l_min) + "," + r.result->rr_source + "," +
                     num("%.3f", r.result->quality) + "," + std::to_string(r.result->breaths.size())
               : std::string(",,,,,,,,,,,")) +
          "," +
          (r.paper ? num("%.6g", r.paper->paper_vt_ml) + "," + num("%.6g", r.paper->paper_rr_bpm) +
                         "," + num("%.6g", r.paper->paper_it_s)
                   : std::string(",,")) +
          "," +
          (g.measured
               ? csvnum(g.measured->thorax_share_pct) + "," + csvnum(g.measured->left_share_pct) +
                     "," + csvnum(g.measured->taa_deg) + "," + csvnum(g.measured->abdomen_lag_deg) +
                     "," + std::to_string(g.measured->paradoxical)
               : std::string(",,,,")) +
          "," +
          (g.truth ? csvnum(g.truth->thorax_share_pct) + "," + csvnum(g.truth->left_share_pct) +
                         "," + csvnum(g.truth->taa_deg) + "," + csvnum(g.truth->abdomen_lag_deg)
                   : std::string(",,,")) +
          "," + err + "\n";
    }
  }
  vj["rmsd"] = rmsd_json;
  write_text_file((out / "validation.json").string(), vj.dump(1) + "\n");
  write_text_file((out / "validation.csv").string(), csv);
  std::printf("\nwrote %s and validation.csv; per-session outputs under %s/<method>/\n",
              (out / "validation.json").string().c_str(), out.string().c_str());
}

}  // namespace

void add_validate_command(CLI::App& app) {
  auto args = std::make_shared<ValidateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "validate",
      "Calibrate and process every session of DIR with a reference.json; compare with the "
      "reference and the paper's Table 2");
  cmd->add_option("dir", args->dir,
                  "Folder of sessions (as `breathcam simulate` writes), or of folders of "
                  "recordings, each with its "
                  "reference.json")
      ->required();
  cmd->add_option("-o,--out", args->out, "Output folder (default DIR/validation)");
  cmd->add_option("--rig", args->rig, "Use this rig instead of calibrating from DIR/calib");
  cmd->add_option("--method", args->method, "Volume method")
      ->capture_default_str()
      ->check(CLI::IsMember({"heightfield", "poisson"}));
  cmd->add_option("--methods", args->methods, "all: every method, one table each")
      ->check(CLI::IsMember({"all"}));
  add_pipeline_flags(cmd, args->pipeline, false);
  cmd->callback([args] { run(*args); });
}

}  // namespace breathcam::app
