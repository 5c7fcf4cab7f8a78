// Not a Google Benchmark: the heightfield curve against the simulator's truth
// (issue 12, items 3 and 4; the tables of docs/volume.md). Each case builds a
// paper-table1 or adult session in memory, processes it with the true rig and
// the hand ROI, and prints the slope of the least-squares line from the truth
// to the curve (1: breaths of the right size) and the rms residual about it.
//
//   volume_accuracy [--gain] [--field] [--where] [--holes] [--map] [--cell-mm MM]
//                   [--hole-fill-cells N] [--duration S] [--seed N]
//
// --gain: one thing varied at a time on exp06 and exp09 (the gain's error
// budget); --field: every mattress-field order with and without the
// simulator's smooth per-frame error (frame_field_sigma_mm 0.3 mm); --where:
// where along the body the gain is lost, against the torso mesh drawn from
// above (the head's shadow, the ends' unseen walls); --holes: the gain lost in
// measured, hole-filled and empty cells, as processed (--cell-mm,
// --hole-fill-cells), on exp01, exp06 and exp09; --map: the same with a map of
// the loss (1e-4 of the slope per block of 6 × 6 cells, x along the body) and
// of how often each block is a hole (%). None: --gain, --field and --where.
// Each case takes a few seconds a simulated second.
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "io/frame_source.h"
#include "sim/presets.h"
#include "sim/simulation.h"
#include "volume/height_grid.h"
#include "volume/heightfield_volume.h"

using namespace breathcam;

namespace {

struct Agreement {
  double slope = 0, residual_ml = 0;
};

Agreement run(const sim::SessionSpec& spec, const sim::Preset& p, const HeightfieldOptions& ho,
              double roi_grow_m) {
  const sim::SimulatedSession s(spec);
  Roi roi = sim::hand_roi(spec.scene.phantom);
  roi.min.head<2>().array() -= roi_grow_m;
  roi.max.head<2>().array() += roi_grow_m;
  HeightfieldVolume hv(s.cameras(), s.true_rig(p.board), roi, ho);
  std::vector<VolumeSample> c;
  for (auto src = s.frame_source(); auto f = src->next();)
    for (const auto& v : hv.push(*f)) c.push_back(v);
  for (const auto& v : hv.finish()) c.push_back(v);
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& q : c) {
    const double x = s.torso_volume_ml(q.t_s), y = q.volume_ml;
    n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  Agreement a;
  a.slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double icpt = (sy - a.slope * sx) / n;
  double r = 0;
  for (const auto& q : c) {
    const double e = q.volume_ml - icpt - a.slope * s.torso_volume_ml(q.t_s);
    r += e * e;
  }
  a.residual_ml = std::sqrt(r / n);
  return a;
}

sim::Preset preset(const std::string& name, int experiment, double duration, uint64_t seed,
                   double elevation_deg = 45) {
  sim::PresetOptions o;
  if (experiment > 0) o.experiments = {experiment};
  o.duration_s = duration;
  o.seed = seed;
  o.rig.elevation_deg = elevation_deg;
  return sim::make_preset(name, o);
}

// The ideal sensor rounds a noise-free depth to whole mm, and that rounding,
// undithered, moves the slope by itself: half the Kinect's axial noise dithers it.
void dithered_ideal(sim::SessionSpec& s) {
  for (auto& c : s.cameras) {
    c.sensor = sim::SensorModel::ideal();
    c.sensor.axial_noise = true;
    c.sensor.axial_noise_scale = 0.5;
  }
}

void gain_budget(double duration, uint64_t seed) {
  using Tweak = std::function<void(sim::SessionSpec&, HeightfieldOptions&, double&)>;
  struct Case {
    const char* name;
    Tweak tweak;
    double elevation = 45;
  };
  const std::vector<Case> cases = {
      {"default sensor and rig", [](auto&, auto&, auto&) {}},
      {"dithered ideal", [](auto& s, auto&, auto&) { dithered_ideal(s); }},
      {"… cameras synchronised, no jitter, no lost frames",
       [](auto& s, auto&, auto&) {
         dithered_ideal(s);
         for (auto& c : s.cameras) c.phase_s = 0, c.jitter_s = 0, c.drop_prob = 0;
       }},
      {"… 6 mm cells", [](auto& s, auto& h, auto&) { dithered_ideal(s), h.cell_m = 0.006; }},
      {"… 1.5 mm cells", [](auto& s, auto& h, auto&) { dithered_ideal(s), h.cell_m = 0.0015; }},
      {"… 1 mm cells", [](auto& s, auto& h, auto&) { dithered_ideal(s), h.cell_m = 0.001; }},
      {"… no hole filling",
       [](auto& s, auto& h, auto&) { dithered_ideal(s), h.hole_fill_cells = 0; }},
      {"… no mattress reference",
       [](auto& s, auto& h, auto&) { dithered_ideal(s), h.mattress_reference = false; }},
      {"… ROI 3 cm larger on every side",
       [](auto& s, auto&, auto& grow) { dithered_ideal(s), grow = 0.03; }},
      {"… steps up to 5 cm drawn",
       [](auto& s, auto& h, auto&) { dithered_ideal(s), h.max_step_m = 0.05; }},
      {"… cameras at 60° elevation", [](auto& s, auto&, auto&) { dithered_ideal(s); }, 60},
      {"… cameras at 75° elevation", [](auto& s, auto&, auto&) { dithered_ideal(s); }, 75},
      {"default sensor without edge jitter and flying pixels",
       [](auto& s, auto&, auto&) {
         for (auto& c : s.cameras) c.sensor.lateral_sigma_px = 0, c.sensor.flying_pixel_prob = 0;
       }},
  };
  std::printf("Gain budget (%.0f s, seed %llu, true rig, hand ROI): slope / residual mL\n\n",
              duration, static_cast<unsigned long long>(seed));
  std::printf("| variant | exp06 (250 mL) | exp09 (100 mL) |\n|---|---|---|\n");
  for (const Case& c : cases) {
    std::printf("| %s |", c.name);
    for (const int e : {6, 9}) {
      const sim::Preset p = preset("paper-table1", e, duration, seed, c.elevation);
      sim::SessionSpec spec = p.sessions[1].spec;
      HeightfieldOptions ho;
      double grow = 0;
      c.tweak(spec, ho, grow);
      const Agreement a = run(spec, p, ho, grow);
      std::printf(" %.4f / %.2f |", a.slope, a.residual_ml);
      std::fflush(stdout);
    }
    std::printf("\n");
  }
}

void field_orders(double duration, uint64_t seed) {
  std::printf(
      "\nMattress field (%.0f s, seed %llu, true rig, hand ROI): residual mL about the line on "
      "the truth\n\n",
      duration, static_cast<unsigned long long>(seed));
  std::printf(
      "| session | frame field | order 0 | 1 | 2 | 3 | auto |\n|---|---|---|---|---|---|---|\n");
  struct Session {
    const char* label;
    const char* preset;
    int experiment;
  };
  for (const Session& ss :
       {Session{"adult", "adult-ventilated", 0}, Session{"infant exp01", "paper-table1", 1},
        Session{"infant exp10", "paper-table1", 10}})
    for (const double field : {0.0, 0.3}) {
      const sim::Preset p = preset(ss.preset, ss.experiment, duration, seed);
      sim::SessionSpec spec = p.sessions[1].spec;
      for (auto& c : spec.cameras) c.sensor.frame_field_sigma_mm = field;
      std::printf("| %s | %.1f mm |", ss.label, field);
      for (const int order : {0, 1, 2, 3, -1}) {
        HeightfieldOptions ho;
        ho.mattress.field_order = order;
        std::printf(" %.2f |", run(spec, p, ho, 0).residual_ml);
        std::fflush(stdout);
      }
      std::printf("\n");
    }
}

// The least-squares slope of y(k) on the truth: how much of each mL of the
// true volume's change y follows.
template <typename Y>
double slope_on_truth(const std::vector<double>& truth, Y y) {
  const size_t n = truth.size();
  double mt = 0, my = 0;
  for (size_t k = 0; k < n; ++k) mt += truth[k] / n, my += y(k) / n;
  double sty = 0, stt = 0;
  for (size_t k = 0; k < n; ++k)
    sty += (truth[k] - mt) * (y(k) - my), stt += (truth[k] - mt) * (truth[k] - mt);
  return sty / stt;
}

// The torso mesh at t drawn from above onto a grid like `like` (what a camera
// above every cell would see); `v` is scratch for the vertices.
HeightGrid drawn_torso(const sim::SimulatedSession& s, double t, const HeightGrid& like,
                       std::vector<Eigen::Vector3d>& v) {
  HeightGrid d = like;
  d.clear();
  s.torso_vertices(t, v);
  for (const auto& f : s.scene().torso()->faces())
    detail::draw_from_above(v[f[0]].cast<float>(), v[f[1]].cast<float>(), v[f[2]].cast<float>(),
                            1.0f, d);
  return d;
}

// Where the gain goes: each cell's regression on the truth, measured and as
// the torso mesh drawn from above onto the same grid (what a camera above
// every cell would see), summed by part of the torso. Dithered ideal sensor,
// 1.5 mm cells, with and without the head.
void where_lost(double duration, uint64_t seed) {
  std::printf(
      "\nWhere the gain goes (%.0f s, seed %llu, dithered ideal, 1.5 mm cells, true rig, hand "
      "ROI): slope measured / of the torso mesh drawn from above; measured minus drawn, by part "
      "along the body\n\n",
      duration, static_cast<unsigned long long>(seed));
  std::printf(
      "| session | measured / drawn | foot-end fifth | middle | neck-end fifth |\n"
      "|---|---|---|---|---|\n");
  for (const bool head : {true, false})
    for (const int e : {6, 9}) {
      const sim::Preset p = preset("paper-table1", e, duration, seed);
      sim::SessionSpec spec = p.sessions[1].spec;
      dithered_ideal(spec);
      spec.scene.head = head;
      const sim::SimulatedSession s(spec);
      HeightfieldOptions ho;
      ho.cell_m = 0.0015;
      HeightfieldVolume hv(s.cameras(), s.true_rig(p.board), sim::hand_roi(spec.scene.phantom), ho);
      std::vector<std::vector<float>> meas, drawn;
      std::vector<double> truth;
      std::vector<Eigen::Vector3d> v;
      hv.set_observer([&](const VolumeSample& q, const HeightGrid& g, double) {
        truth.push_back(s.torso_volume_ml(q.t_s));
        meas.push_back(g.h);
        drawn.push_back(drawn_torso(s, q.t_s, g, v).h);
      });
      for (auto src = s.frame_source(); auto f = src->next();) hv.push(*f);
      hv.finish();
      const HeightGrid& g = hv.last_grid();
      const double cell_ml = g.cell_m * g.cell_m * 1e6;
      auto h = [](float x) { return std::isnan(x) ? 0.0 : static_cast<double>(x); };
      double sm = 0, sd = 0, part[3] = {0, 0, 0};
      const auto& ph = spec.scene.phantom;
      for (size_t c = 0; c < g.h.size(); ++c) {
        const double gm = slope_on_truth(truth, [&](size_t k) { return h(meas[k][c]); }) * cell_ml;
        const double gd = slope_on_truth(truth, [&](size_t k) { return h(drawn[k][c]); }) * cell_ml;
        sm += gm, sd += gd;
        const double x = (g.x0 + (c % g.nx + 0.5) * g.cell_m - ph.center.x()) / ph.half_length_m;
        part[x < -0.6 ? 0 : x > 0.6 ? 2 : 1] += gm - gd;
      }
      std::printf("| exp%02d%s | %.4f / %.4f | %+.4f | %+.4f | %+.4f |\n", e,
                  head ? "" : ", no head", sm, sd, part[0], part[1], part[2]);
      std::fflush(stdout);
    }
}

// Where the gain goes by the kind of cell (default sensor, 3 mm cells, as processed): cells
// some camera measured, cells hole filling gave a height, cells left empty; for each, the slope
// on the truth of their summed volume, measured and of the torso mesh drawn from above onto
// the same cells in the same frame (their difference is that kind's loss).
void holes_lost(double duration, uint64_t seed, const HeightfieldOptions& base, bool map) {
  std::printf(
      "\nWhere the gain goes by kind of cell (%.0f s, seed %llu, default sensor, true rig, hand "
      "ROI, %.1f mm cells, holes filled up to %d cells): slope measured / drawn; by kind, "
      "measured − drawn (share of cells)\n\n",
      duration, static_cast<unsigned long long>(seed), base.cell_m * 1e3, base.hole_fill_cells);
  std::printf(
      "| session | measured / drawn | measured cells | filled cells | empty cells |\n"
      "|---|---|---|---|---|\n");
  for (const int e : {1, 6, 9}) {
    const sim::Preset p = preset("paper-table1", e, duration, seed);
    const sim::SessionSpec spec = p.sessions[1].spec;
    const sim::SimulatedSession s(spec);
    HeightfieldVolume hv(s.cameras(), s.true_rig(p.board), sim::hand_roi(spec.scene.phantom), base);
    // Per frame: truth, then measured and drawn volume by kind (0 measured, 1 filled, 2 empty),
    // and the kinds' shares of the cells; with --map, every cell's measured and drawn height
    // (empty: 0) and how many frames it was a hole.
    std::vector<double> truth;
    std::vector<std::array<double, 3>> vm, vd, share;
    std::vector<Eigen::Vector3d> v;
    std::vector<std::vector<float>> cm, cd;
    std::vector<double> holes;
    int nx = 0;
    const double cell_ml = base.cell_m * base.cell_m * 1e6;
    hv.set_observer([&](const VolumeSample& q, const HeightGrid& g, double) {
      truth.push_back(s.torso_volume_ml(q.t_s));
      const HeightGrid d = drawn_torso(s, q.t_s, g, v);
      std::array<double, 3> m{0, 0, 0}, dr{0, 0, 0}, n{0, 0, 0};
      for (size_t c = 0; c < g.h.size(); ++c) {
        const int kind = g.w[c] > 0 ? 0 : std::isnan(g.h[c]) ? 2 : 1;
        if (kind != 2) m[kind] += g.h[c] * cell_ml;
        if (!std::isnan(d.h[c])) dr[kind] += d.h[c] * cell_ml;
        n[kind] += 1.0 / g.h.size();
      }
      vm.push_back(m), vd.push_back(dr), share.push_back(n);
      if (!map) return;
      if (cm.empty()) cm.resize(g.h.size()), cd.resize(g.h.size()), holes.assign(g.h.size(), 0);
      nx = g.nx;
      for (size_t c = 0; c < g.h.size(); ++c) {
        cm[c].push_back(std::isnan(g.h[c]) ? 0.f : g.h[c]);
        cd[c].push_back(std::isnan(d.h[c]) ? 0.f : d.h[c]);
        holes[c] += g.w[c] > 0 ? 0.0 : 1.0;
      }
    });
    for (auto src = s.frame_source(); auto f = src->next();) hv.push(*f);
    hv.finish();
    const size_t n = truth.size();
    double sm = 0, sd = 0, part[3], sh[3] = {0, 0, 0};
    for (int kind = 0; kind < 3; ++kind) {
      const double a = slope_on_truth(truth, [&](size_t k) { return vm[k][kind]; });
      const double b = slope_on_truth(truth, [&](size_t k) { return vd[k][kind]; });
      sm += a, sd += b, part[kind] = a - b;
      for (size_t k = 0; k < n; ++k) sh[kind] += share[k][kind] / n;
    }
    if (map) {
      const int ny = static_cast<int>(cm.size()) / nx, B = 6;
      // Each block of B × B cells: its loss (1e-4 of the slope), then how often it was a hole (%).
      for (int bj = 0; bj < ny; bj += B) {
        std::string share_row;
        for (int bi = 0; bi < nx; bi += B) {
          double loss = 0, hole = 0;
          int cells = 0;
          for (int j = bj; j < std::min(ny, bj + B); ++j)
            for (int i = bi; i < std::min(nx, bi + B); ++i, ++cells) {
              const size_t c = static_cast<size_t>(j) * nx + i;
              loss += (slope_on_truth(truth, [&](size_t k) { return cm[c][k]; }) -
                       slope_on_truth(truth, [&](size_t k) { return cd[c][k]; })) *
                      cell_ml;
              hole += holes[c] / n;
            }
          std::printf("%5.0f", loss * 1e4);
          char buf[8];
          std::snprintf(buf, sizeof buf, "%3.0f", 100 * hole / cells);
          share_row += buf;
        }
        std::printf("   |%s\n", share_row.c_str());
      }
    }
    std::printf("| exp%02d | %.4f / %.4f | %+.4f (%.2f) | %+.4f (%.2f) | %+.4f (%.2f) |\n", e, sm,
                sd, part[0], sh[0], part[1], sh[1], part[2], sh[2]);
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  bool gain = false, field = false, where = false, holes = false, map = false;
  HeightfieldOptions base;
  double duration = 6;
  uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--gain") {
      gain = true;
    } else if (a == "--field") {
      field = true;
    } else if (a == "--where") {
      where = true;
    } else if (a == "--holes") {
      holes = true;
    } else if (a == "--map") {
      map = true;
    } else if (a == "--cell-mm" && i + 1 < argc) {
      base.cell_m = std::atof(argv[++i]) * 1e-3;
    } else if (a == "--hole-fill-cells" && i + 1 < argc) {
      base.hole_fill_cells = std::atoi(argv[++i]);
    } else if (a == "--duration" && i + 1 < argc) {
      duration = std::atof(argv[++i]);
    } else if (a == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr,
                   "usage: volume_accuracy [--gain] [--field] [--where] [--holes] [--map] "
                   "[--cell-mm MM] [--hole-fill-cells N] [--duration S] [--seed N]\n");
      return 2;
    }
  }
  if (!(duration > 0)) {
    std::fprintf(stderr, "volume_accuracy: --duration must be positive\n");
    return 2;
  }
  if (!gain && !field && !where && !holes && !map) gain = field = where = true;
  if (gain) gain_budget(duration, seed);
  if (field) field_orders(duration, seed);
  if (where) where_lost(duration, seed);
  if (holes || map) holes_lost(duration, seed, base, map);
  return 0;
}
