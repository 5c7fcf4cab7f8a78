// Breath detection under noise (issue 11): simulated volume curves, sampled
// like a camera, with white noise, a slow drift and one movement, analysed by
// analyse_breaths() with default options (or without the whole-breath fit,
// --no-breath-fit) and scored against the simulator's
// true breaths. One row per cell (pattern × fps × SNR), summed over seeds.
// A measurement, not a test: the exit code is 0 unless --check is given.
//
//   ./build/bench/breath_sweep [--seeds N] [--duration S] [--no-drift] [--no-motion]
//       [--no-breath-fit] [--timestamp-jitter-ms J] [--threads N] [--markdown]
//       [--csv FILE] [--check] [--verbose] [--dump DIR] [--pattern I] [--fps F] [--snr S]
//
// SNR is per sample: the mean true Vt over the run's complete breaths ÷ the
// noise σ. See print_definitions() for exactly what is counted.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "breath/breath_analysis.h"
#include "io/types.h"
#include "io/volume_csv.h"
#include "sim/breathing.h"

using namespace breathcam;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFps[] = {7, 15, 30};
constexpr double kSnr[] = {0.3, 0.5, 1, 2, 3, 5, 10};
constexpr double kBaselineMl = 1000;   // the torso's volume under the breathing
constexpr double kMatchShare = 0.3;    // a match: peaks within 0.3 × the true period
constexpr double kEdgeShare = 0.5;     // edge margins, in true periods
constexpr double kRrToleranceBpm = 1;  // the goal's RR tolerance
constexpr double kMovementLengthS = 1.5;
constexpr double kMovementHeightVt = 4;   // the movement's height, in mean Vt
constexpr double kMovementMarginS = 0.5;  // detections this close to it are "at the movement"
constexpr double kDriftAmplitudeVt = 0.5;

// ---------------------------------------------------------------------------
// Command line

struct Options {
  int seeds = 10;
  double duration_s = 60;
  bool drift = true;
  bool motion = true;
  double jitter_ms = 0;
  int threads = 2;
  bool markdown = false;
  std::string csv;
  bool check = false;
  bool verbose = false;  // list every run's missed and false breaths
  std::string dump;      // write every run's curve here (volume.csv form), for `breathcam analyse`
  bool breath_fit = true;  // --no-breath-fit: the local extremum fits only
  // Only these cells (negative: all): a pattern's index in patterns(), a
  // frame rate, an SNR. Seeds and draws are those of the whole sweep.
  int pattern = -1;
  double fps = -1, snr = -1;
};

void usage() {
  std::fprintf(stderr,
               "usage: breath_sweep [--seeds N] [--duration S] [--no-drift] [--no-motion]\n"
               "                    [--no-breath-fit] [--timestamp-jitter-ms J] [--threads N]\n"
               "                    [--markdown] [--csv FILE] [--check] [--verbose] [--dump DIR]\n"
               "                    [--pattern I] [--fps F] [--snr S]\n"
               "The markdown table goes to stdout with --markdown, or when no --csv is given.\n");
}

// False on a bad or unknown argument.
bool parse_args(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--no-drift") {
      o.drift = false;
    } else if (a == "--no-motion") {
      o.motion = false;
    } else if (a == "--no-breath-fit") {
      o.breath_fit = false;
    } else if (a == "--markdown") {
      o.markdown = true;
    } else if (a == "--check") {
      o.check = true;
    } else if (a == "--verbose") {
      o.verbose = true;
    } else if (a == "--dump" && has_value) {
      o.dump = argv[++i];
    } else if (a == "--seeds" && has_value) {
      o.seeds = std::atoi(argv[++i]);
    } else if (a == "--duration" && has_value) {
      o.duration_s = std::atof(argv[++i]);
    } else if (a == "--timestamp-jitter-ms" && has_value) {
      o.jitter_ms = std::atof(argv[++i]);
    } else if (a == "--threads" && has_value) {
      o.threads = std::atoi(argv[++i]);
    } else if (a == "--csv" && has_value) {
      o.csv = argv[++i];
    } else if (a == "--pattern" && has_value) {
      o.pattern = std::atoi(argv[++i]);
    } else if (a == "--fps" && has_value) {
      o.fps = std::atof(argv[++i]);
    } else if (a == "--snr" && has_value) {
      o.snr = std::atof(argv[++i]);
    } else {
      return false;
    }
  }
  if (o.csv.empty()) o.markdown = true;
  return o.seeds >= 1 && o.duration_s >= 10 && o.jitter_ms >= 0 && o.threads >= 1;
}

// ---------------------------------------------------------------------------
// Breathing patterns (each a row group of the table)

struct Pattern {
  const char* name;
  bool ventilated;
  sim::VentilatorSettings vent;
  sim::SpontaneousSettings spont;
};

std::vector<Pattern> patterns() {
  std::vector<Pattern> p;
  auto ventilated = [&](const char* name, double vt, double rr, double it, double tau) {
    Pattern x{name, true, {}, {}};
    x.vent.vt_ml = vt, x.vent.rr_bpm = rr, x.vent.it_s = it, x.vent.tau_s = tau;
    p.push_back(x);
  };
  auto spontaneous = [&](const char* name, double vt, double rr, double it, double tau) {
    Pattern x{name, false, {}, {}};  // the coefficients of variation: the defaults
    x.spont.vt_ml = vt, x.spont.rr_bpm = rr, x.spont.it_s = it, x.spont.tau_s = tau;
    p.push_back(x);
  };
  ventilated("ventilated adult 500 mL 20/min", 500, 20, 0.9, 0.4);
  ventilated("ventilated infant 10 mL 50/min", 10, 50, 0.5, 0.15);
  spontaneous("spontaneous adult 400 mL 15/min", 400, 15, 1.4, 0.6);
  const sim::SpontaneousSettings defaults;
  spontaneous("spontaneous infant 30 mL 40/min", defaults.vt_ml, defaults.rr_bpm, defaults.it_s,
              defaults.tau_s);
  // Like real chest-depth recordings of a resting adult: slow and deep.
  spontaneous("slow paced adult 500 mL 10/min", 500, 10, 2.0, 1.0);
  return p;
}

// ---------------------------------------------------------------------------
// Seeding: every random draw of a run comes from a stream named by
// (pattern, fps, SNR, seed, purpose), so runs do not depend on thread order.
// The breathing curve's stream leaves out fps and SNR: a seed is the same
// patient at every rate and noise level.

uint64_t splitmix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

uint64_t stream(std::initializer_list<uint64_t> parts) {
  uint64_t h = 0x5eed;
  for (uint64_t p : parts) h = splitmix(h ^ p);
  return h;
}

enum Purpose : uint64_t { kCurve = 1, kSampling, kNoise, kDrift, kMovement };

// ---------------------------------------------------------------------------
// One run: the curve, its truth, its samples, the analysis, the score

// The true breaths of one run and their figures.
struct Truth {
  std::vector<sim::Breath> breaths;  // every breath whose peak lies in the sampled span…
  std::vector<bool> complete;        // …start ≥ first sample, end ≤ last sample
  std::vector<bool> scored;          // complete, not at an edge, not under the movement
  const sim::Breath *first = nullptr, *last = nullptr;  // the first and last complete ones
  double rr_bpm = 0;                                    // eq. 4 over the complete breaths
  double vt_ml = 0, it_s = 0;                           // means over the complete breaths
};

// The movement: a raised-cosine bump on the curve (the patient shifts).
struct Movement {
  bool on = false;
  double start_s = 0, height_ml = 0;
  double end_s() const { return start_s + kMovementLengthS; }
  double at(double t) const {
    if (!on || t <= start_s || t >= end_s()) return 0;
    return height_ml * 0.5 * (1 - std::cos(2 * kPi * (t - start_s) / kMovementLengthS));
  }
};

// Slow baseline drift: a sine of period 20–40 s (breathing is much faster).
struct Drift {
  double amplitude_ml = 0, period_s = 30, phase = 0;
  double at(double t) const { return amplitude_ml * std::sin(2 * kPi * t / period_s + phase); }
};

double period_of(const sim::Breath& b) {
  return b.t_end_s() - b.t_start_s;
}

sim::BreathingCurve make_curve(const Pattern& p, double duration_s, uint64_t seed) {
  if (!p.ventilated) return sim::BreathingCurve::spontaneous(p.spont, duration_s, seed);
  std::mt19937_64 rng(seed);
  const double period = 60 / p.vent.rr_bpm;
  const double phase = std::uniform_real_distribution<double>(0, period)(rng);
  return sim::BreathingCurve::ventilator(p.vent, duration_s, phase);
}

// Frame times: a random start offset within the first frame, then every
// 1/fps, each frame moved by up to ±jitter (uniform; at most 0.45 of a frame,
// so the order holds). The curve is sampled at these very times.
std::vector<double> frame_times(double fps, double duration_s, double jitter_s, uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double dt = 1 / fps;
  const double j = std::min(jitter_s, 0.45 * dt);
  const double t0 = std::uniform_real_distribution<double>(0, dt)(rng);
  std::uniform_real_distribution<double> jitter(-j, j);
  std::vector<double> t;
  for (int k = 0; t0 + k * dt < duration_s; ++k)
    t.push_back(t0 + k * dt + (j > 0 ? jitter(rng) : 0));
  return t;
}

// The true breaths with their peak inside [first, last] sample. The complete
// ones (start ≥ first sample, end ≤ last sample) are the truth: eq. 4 over
// their peaks, their mean Vt and IT. A cut breath (its peak inside, an end
// outside) is not, but a detection of it is no false breath either. A
// complete breath is scored unless less than half its period of curve lies
// before its start or after its end (the analysis may legitimately drop it
// there) or it overlaps the movement.
Truth truth_of(const sim::BreathingCurve& c, double first_s, double last_s, const Movement& m) {
  Truth t;
  for (const sim::Breath& b : c.breaths())
    if (b.t_peak_s() >= first_s && b.t_peak_s() <= last_s) t.breaths.push_back(b);
  std::vector<const sim::Breath*> complete;
  for (const sim::Breath& b : t.breaths) {
    const bool whole = b.t_start_s >= first_s && b.t_end_s() <= last_s;
    const double margin = kEdgeShare * period_of(b);
    const bool edge = b.t_start_s < first_s + margin || b.t_end_s() > last_s - margin;
    const bool moved = m.on && b.t_start_s < m.end_s() && b.t_end_s() > m.start_s;
    t.complete.push_back(whole);
    t.scored.push_back(whole && !edge && !moved);
    if (whole) complete.push_back(&b);
  }
  const size_t n = complete.size();
  for (const sim::Breath* b : complete) {
    t.vt_ml += b->vt_ml / n;
    t.it_s += (b->t_peak_s() - b->t_start_s) / n;  // as the analysis defines IT
  }
  if (n == 0) return t;
  t.first = complete.front(), t.last = complete.back();
  if (n >= 2) t.rr_bpm = 60.0 * (n - 1) / (t.last->t_peak_s() - t.first->t_peak_s());
  return t;
}

// How one run's detected breaths compare with the truth.
struct Score {
  int scored_true = 0;  // true breaths scored
  int found = 0;        // of those, matched by a detection
  int counted = 0;      // detections whose peak lies inside the scoring window
  int neutral = 0;      // of those, matched to an unscored true breath
  int at_movement = 0;  // … unmatched at the movement, the first of them (counted once)
  int false_ = 0;       // … unmatched otherwise
  std::vector<double> missed_peaks_s, false_peaks_s;  // for --verbose
};

// Matches detections to true breaths one-to-one, closest peaks first, within
// 0.3 of the true breath's period. Only detections with their peak inside
// [first true start − 0.5 period, last true end + 0.5 period] are counted.
Score score(const std::vector<BreathEvent>& detected, const Truth& truth, const Movement& m) {
  Score s;
  for (bool sc : truth.scored) s.scored_true += sc;
  if (!truth.first) return s;
  const double lo = truth.first->t_start_s - kEdgeShare * period_of(*truth.first);
  const double hi = truth.last->t_end_s() + kEdgeShare * period_of(*truth.last);
  std::vector<const BreathEvent*> counted;
  for (const BreathEvent& d : detected)
    if (d.t_peak_s >= lo && d.t_peak_s <= hi) counted.push_back(&d);
  s.counted = static_cast<int>(counted.size());

  struct Pair {
    double distance;
    size_t d, t;
  };
  std::vector<Pair> pairs;
  for (size_t i = 0; i < counted.size(); ++i)
    for (size_t j = 0; j < truth.breaths.size(); ++j) {
      const double dist = std::abs(counted[i]->t_peak_s - truth.breaths[j].t_peak_s());
      if (dist <= kMatchShare * period_of(truth.breaths[j])) pairs.push_back({dist, i, j});
    }
  std::sort(pairs.begin(), pairs.end(),
            [](const Pair& a, const Pair& b) { return a.distance < b.distance; });
  std::vector<bool> d_used(counted.size()), t_used(truth.breaths.size());
  for (const Pair& p : pairs) {
    if (d_used[p.d] || t_used[p.t]) continue;
    d_used[p.d] = t_used[p.t] = true;
    if (truth.scored[p.t])
      ++s.found;
    else
      ++s.neutral;
  }
  for (size_t j = 0; j < truth.breaths.size(); ++j)
    if (truth.scored[j] && !t_used[j]) s.missed_peaks_s.push_back(truth.breaths[j].t_peak_s());
  for (size_t i = 0; i < counted.size(); ++i) {
    if (d_used[i]) continue;
    const double t = counted[i]->t_peak_s;
    const bool near_movement =
        m.on && t >= m.start_s - kMovementMarginS && t <= m.end_s() + kMovementMarginS;
    if (near_movement && s.at_movement == 0)
      ++s.at_movement;
    else
      ++s.false_, s.false_peaks_s.push_back(t);
  }
  return s;
}

struct RunResult {
  Score score;
  double true_rr = 0, true_vt = 0, true_it = 0;
  bool movement_measured = false;  // a breath over 2 × Vt at the movement was reported
  bool exception = false;
  std::string what;  // the exception's message
  BreathSummary summary;
};

struct Cell {
  size_t pattern;
  double fps, snr;
};

RunResult run_one(const Options& o, const Pattern& p, size_t pattern_index, const Cell& cell,
                  int seed) {
  const auto fps_key = static_cast<uint64_t>(std::lround(cell.fps));
  const auto snr_key = static_cast<uint64_t>(std::lround(cell.snr * 1000));
  const auto named = [&](Purpose what) {
    return stream({pattern_index, fps_key, snr_key, static_cast<uint64_t>(seed), what});
  };
  const sim::BreathingCurve curve =
      make_curve(p, o.duration_s, stream({pattern_index, static_cast<uint64_t>(seed), kCurve}));
  const std::vector<double> t =
      frame_times(cell.fps, o.duration_s, o.jitter_ms / 1000, named(kSampling));

  // The movement's place first (the truth leaves out the breaths it covers),
  // its height once the truth's Vt is known.
  Movement m;
  std::mt19937_64 mrng(named(kMovement));
  m.on = o.motion;
  const double centre =
      std::uniform_real_distribution<double>(0.25 * o.duration_s, 0.75 * o.duration_s)(mrng);
  m.start_s = centre - 0.5 * kMovementLengthS;
  const Truth truth = truth_of(curve, t.front(), t.back(), m);
  m.height_ml = kMovementHeightVt * truth.vt_ml;

  Drift drift;
  std::mt19937_64 drng(named(kDrift));
  drift.amplitude_ml = o.drift ? kDriftAmplitudeVt * truth.vt_ml : 0;
  drift.period_s = std::uniform_real_distribution<double>(20, 40)(drng);
  drift.phase = std::uniform_real_distribution<double>(0, 2 * kPi)(drng);

  std::mt19937_64 nrng(named(kNoise));
  std::normal_distribution<double> noise(0, truth.vt_ml / cell.snr);
  std::vector<VolumeSample> samples;
  samples.reserve(t.size());
  for (double ti : t)
    samples.push_back(
        {ti, kBaselineMl + curve.volume_ml(ti) + drift.at(ti) + m.at(ti) + noise(nrng)});

  if (!o.dump.empty()) {
    char name[160];
    std::snprintf(name, sizeof name, "%s/p%zu_fps%g_snr%g_seed%d.csv", o.dump.c_str(),
                  pattern_index, cell.fps, cell.snr, seed);
    write_volume_csv(name, samples);
  }
  RunResult r;
  r.true_rr = truth.rr_bpm, r.true_vt = truth.vt_ml, r.true_it = truth.it_s;
  try {
    BreathOptions bo;
    bo.fit.enabled = o.breath_fit;
    r.summary = analyse_breaths(samples, bo);
  } catch (const std::exception& e) {
    r.exception = true;
    r.what = e.what();
    r.summary = {};
  }
  r.score = score(r.summary.breaths, truth, m);
  for (const BreathEvent& b : r.summary.breaths)
    if (m.on && b.t_peak_s >= m.start_s - kMovementMarginS &&
        b.t_peak_s <= m.end_s() + kMovementMarginS && b.vt_ml > 2 * truth.vt_ml)
      r.movement_measured = true;
  return r;
}

// ---------------------------------------------------------------------------
// Per-cell summary

double median(std::vector<double> x) {
  if (x.empty()) return NAN;
  std::sort(x.begin(), x.end());
  const size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

enum class Goal { None, Pass, Fail };

struct CellStats {
  Cell cell;
  int runs = 0;
  Score total;            // summed over the runs
  int movement_runs = 0;  // runs where the movement was measured as a breath
  int rr_given = 0, rr_within = 0, rr_wrong = 0;
  double rr_max_err = 0;                    // over the runs that gave a rate
  double vt_err_pct = NAN, it_err_s = NAN;  // medians over the runs that gave them
  int exceptions = 0;
  std::vector<std::string> oddities;
  Goal goal = Goal::None;

  double found_pct() const {
    return total.scored_true ? 100.0 * total.found / total.scored_true : NAN;
  }
  double false_pct() const { return total.counted ? 100.0 * total.false_ / total.counted : 0; }
};

// Goal cells: SNR ≥ 1 and fps ≥ 15 need ≥ 95 % found, ≤ 2 % false and every
// run's RR within 1 /min (a null is a miss); SNR < 1 needs no wrong rate.
Goal goal_of(const CellStats& s) {
  if (s.cell.snr < 1) return s.rr_wrong == 0 ? Goal::Pass : Goal::Fail;
  if (s.cell.fps < 15) return Goal::None;
  const bool ok = s.found_pct() >= 95 && s.false_pct() <= 2 && s.rr_within == s.runs;
  return ok ? Goal::Pass : Goal::Fail;
}

CellStats summarise(const Cell& cell, const std::vector<RunResult>& runs, const char* name) {
  CellStats s;
  s.cell = cell;
  s.runs = static_cast<int>(runs.size());
  std::vector<double> vt_err, it_err;
  for (size_t seed = 0; seed < runs.size(); ++seed) {
    const RunResult& r = runs[seed];
    const Score& c = r.score;
    s.total.scored_true += c.scored_true, s.total.found += c.found, s.total.counted += c.counted;
    s.total.neutral += c.neutral, s.total.at_movement += c.at_movement;
    s.total.false_ += c.false_;
    s.movement_runs += r.movement_measured;
    char where[160];
    std::snprintf(where, sizeof where, "%s, %g fps, SNR %g, seed %zu", name, cell.fps, cell.snr,
                  seed + 1);
    if (r.exception) {
      ++s.exceptions;
      s.oddities.push_back(std::string(where) + ": exception: " + r.what);
    }
    if (r.summary.vt_ml) vt_err.push_back(100 * (*r.summary.vt_ml - r.true_vt) / r.true_vt);
    if (r.summary.it_s) it_err.push_back(*r.summary.it_s - r.true_it);
    if (!r.summary.rr_bpm) continue;
    const double rr = *r.summary.rr_bpm, err = std::abs(rr - r.true_rr);
    ++s.rr_given;
    (err <= kRrToleranceBpm ? s.rr_within : s.rr_wrong) += 1;
    s.rr_max_err = std::max(s.rr_max_err, err);
    // A rate far off the truth is a different failure from a rate slightly off:
    // a doubled rate means the analysis split breaths, a halved one merged them.
    const double ratio = rr / r.true_rr;
    if (ratio > 1.5 || ratio < 1 / 1.5) {
      char odd[96];
      std::snprintf(odd, sizeof odd, ": RR %.1f /min against %.1f (× %.2f)", rr, r.true_rr, ratio);
      s.oddities.push_back(std::string(where) + odd);
    }
  }
  s.vt_err_pct = median(vt_err);
  s.it_err_s = median(it_err);
  s.goal = goal_of(s);
  return s;
}

// ---------------------------------------------------------------------------
// Output

const char* goal_text(Goal g) {
  return g == Goal::Pass ? "pass" : g == Goal::Fail ? "FAIL" : "–";
}

void print_definitions(const Options& o) {
  std::printf(
      "Breath detection under noise: analyse_breaths() with default options%s on "
      "sim::BreathingCurve curves, %g s per run, %d seeds per cell, drift %s, movement %s, "
      "timestamp jitter ±%g ms.\n\n",
      o.breath_fit ? "" : " but the whole-breath fit", o.duration_s, o.seeds,
      o.drift ? "on (sine, 20–40 s, ±0.5 Vt)" : "off",
      o.motion ? "on (raised cosine, 1.5 s, 4 Vt, in the middle half)" : "off", o.jitter_ms);
  std::printf(
      "- SNR = mean true Vt ÷ per-sample noise σ (white Gaussian).\n"
      "- True breaths: complete within the sampled span (start ≥ first sample, end ≤ last). "
      "True RR = 60 (n − 1) / (last peak − first peak) over them (eq. 4); true Vt, IT: their "
      "means.\n"
      "- Scored true breaths: those, less the ones with under half a period of curve before "
      "their start or after their end (edge), and those overlapping the movement.\n"
      "- Detections counted: peak inside [first true start − 0.5 period, last true end + 0.5 "
      "period]. A match: one-to-one, closest peaks first, within 0.3 × the true breath's "
      "period, against every true breath whose peak lies in the curve (cut ones too).\n"
      "- found = matched scored true ÷ scored true (summed over seeds). false = unmatched "
      "counted detections ÷ counted detections. Neither: a detection matched to an unscored "
      "true breath (edge, cut, under the movement), and the first unmatched one within 0.5 s "
      "of the movement (the movement counted once).\n"
      "- mov: runs in which a breath over 2 × Vt was reported at the movement (it was not "
      "rejected).\n"
      "- RR: runs that gave a rate / of those within 1 /min of the truth / wrong (off by more); "
      "max |ΔRR| over the runs with a rate. Vt, IT: medians over the runs that gave them.\n"
      "- Goal: SNR ≥ 1 and ≥ 15 fps: found ≥ 95 %%, false ≤ 2 %%, every run's RR within 1 /min "
      "(a null is a miss). SNR < 1: no wrong rate (null is fine). 7 fps at SNR ≥ 1: no goal "
      "(–).\n\n");
}

std::string number(double v, const char* f) {
  if (std::isnan(v)) return "–";
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

void print_markdown(const std::vector<CellStats>& cells, const std::vector<Pattern>& pats) {
  std::printf(
      "| pattern | fps | SNR | found | false | mov | RR given | RR ±1 | RR wrong | max |ΔRR| "
      "| Vt err | IT err | goal |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const CellStats& s : cells) {
    const Score& t = s.total;
    std::printf(
        "| %s | %g | %g | %d/%d %s %% | %d/%d %s %% | %d | %d/%d | %d | %d | %s | %s %% | %s s "
        "| %s |\n",
        pats[s.cell.pattern].name, s.cell.fps, s.cell.snr, t.found, t.scored_true,
        number(s.found_pct(), "%.1f").c_str(), t.false_, t.counted,
        number(s.false_pct(), "%.1f").c_str(), s.movement_runs, s.rr_given, s.runs, s.rr_within,
        s.rr_wrong, s.rr_given ? number(s.rr_max_err, "%.2f").c_str() : "–",
        number(s.vt_err_pct, "%+.1f").c_str(), number(s.it_err_s, "%+.3f").c_str(),
        goal_text(s.goal));
  }
  std::printf("\n");
}

bool write_csv(const std::string& path, const std::vector<CellStats>& cells,
               const std::vector<Pattern>& pats) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  std::fprintf(f,
               "pattern,fps,snr,runs,scored_true,found,found_pct,counted,false,false_pct,neutral,"
               "movement_counted_once,movement_runs,rr_given,rr_within_1,rr_wrong,rr_max_abs_err,"
               "vt_err_median_pct,it_err_median_s,exceptions,goal\n");
  auto opt = [](double v) { return std::isnan(v) ? std::string() : number(v, "%.4f"); };
  for (const CellStats& s : cells) {
    const Score& t = s.total;
    std::fprintf(f, "\"%s\",%g,%g,%d,%d,%d,%s,%d,%d,%s,%d,%d,%d,%d,%d,%d,%s,%s,%s,%d,%s\n",
                 pats[s.cell.pattern].name, s.cell.fps, s.cell.snr, s.runs, t.scored_true, t.found,
                 opt(s.found_pct()).c_str(), t.counted, t.false_, opt(s.false_pct()).c_str(),
                 t.neutral, t.at_movement, s.movement_runs, s.rr_given, s.rr_within, s.rr_wrong,
                 s.rr_given ? opt(s.rr_max_err).c_str() : "", opt(s.vt_err_pct).c_str(),
                 opt(s.it_err_s).c_str(), s.exceptions,
                 s.goal == Goal::None ? "" : goal_text(s.goal));
  }
  return std::fclose(f) == 0;
}

std::string times(const std::vector<double>& t) {
  std::string out;
  for (double x : t) out += (out.empty() ? "" : ", ") + number(x, "%.1f");
  return out;
}

// --verbose: every run with a missed or false breath, or a rate null or off, and why.
void print_runs(const std::vector<Cell>& cells, const std::vector<std::vector<RunResult>>& runs,
                const std::vector<Pattern>& pats) {
  std::printf(
      "Runs with a missed or false breath, or a rate null or off by over 1 /min (times "
      "are peaks, s):\n");
  for (size_t c = 0; c < cells.size(); ++c)
    for (size_t seed = 0; seed < runs[c].size(); ++seed) {
      const RunResult& r = runs[c][seed];
      const Score& sc = r.score;
      const bool rr_ok =
          r.summary.rr_bpm && std::abs(*r.summary.rr_bpm - r.true_rr) <= kRrToleranceBpm;
      if (sc.missed_peaks_s.empty() && sc.false_peaks_s.empty() && rr_ok) continue;
      std::printf("- %s, %g fps, SNR %g, seed %zu: RR %s (true %.2f)", pats[cells[c].pattern].name,
                  cells[c].fps, cells[c].snr, seed + 1,
                  r.summary.rr_bpm ? number(*r.summary.rr_bpm, "%.2f").c_str() : "null", r.true_rr);
      if (!sc.missed_peaks_s.empty()) std::printf("; missed %s", times(sc.missed_peaks_s).c_str());
      if (!sc.false_peaks_s.empty()) std::printf("; false %s", times(sc.false_peaks_s).c_str());
      for (const std::string& w : r.summary.warnings) std::printf("; \"%s\"", w.c_str());
      std::printf("\n");
    }
  std::printf("\n");
}

// Goal cells passed, the failing ones, and anything odd (exceptions, rates far off).
int print_verdict(const std::vector<CellStats>& cells, const std::vector<Pattern>& pats) {
  int goal_cells = 0, passed = 0;
  std::vector<std::string> failing, odd;
  for (const CellStats& s : cells) {
    odd.insert(odd.end(), s.oddities.begin(), s.oddities.end());
    if (s.goal == Goal::None) continue;
    ++goal_cells;
    if (s.goal == Goal::Pass) {
      ++passed;
      continue;
    }
    char line[200];
    std::snprintf(line, sizeof line, "%s, %g fps, SNR %g", pats[s.cell.pattern].name, s.cell.fps,
                  s.cell.snr);
    failing.push_back(line);
  }
  std::printf("Goal cells passed: %d of %d.\n", passed, goal_cells);
  if (!failing.empty()) {
    std::printf("Failing:\n");
    for (const std::string& f : failing) std::printf("- %s\n", f.c_str());
  }
  std::printf("Odd runs (exceptions; RR over 1.5 × or under 1/1.5 × the truth): %zu\n", odd.size());
  for (const std::string& x : odd) std::printf("- %s\n", x.c_str());
  return goal_cells - passed;
}

// ---------------------------------------------------------------------------
// Running the sweep on a few threads: each takes the next (cell, seed).

std::vector<std::vector<RunResult>> run_all(const Options& o, const std::vector<Pattern>& pats,
                                            const std::vector<Cell>& cells) {
  std::vector<std::vector<RunResult>> out(cells.size(), std::vector<RunResult>(o.seeds));
  const size_t jobs = cells.size() * static_cast<size_t>(o.seeds);
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t j; (j = next++) < jobs;) {
      const size_t c = j / o.seeds;
      const int seed = static_cast<int>(j % o.seeds) + 1;
      out[c][seed - 1] = run_one(o, pats[cells[c].pattern], cells[c].pattern, cells[c], seed);
    }
  };
  std::vector<std::thread> threads;
  for (int i = 0; i < o.threads; ++i) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse_args(argc, argv, o)) {
    usage();
    return 2;
  }
  const std::vector<Pattern> pats = patterns();
  std::vector<Cell> cells;
  for (size_t p = 0; p < pats.size(); ++p)
    for (double fps : kFps)
      for (double snr : kSnr)
        if ((o.pattern < 0 || static_cast<size_t>(o.pattern) == p) && (o.fps < 0 || o.fps == fps) &&
            (o.snr < 0 || o.snr == snr))
          cells.push_back({p, fps, snr});
  if (cells.empty()) {
    std::fprintf(stderr, "breath_sweep: no cell matches --pattern, --fps and --snr\n");
    return 2;
  }

  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::vector<RunResult>> runs = run_all(o, pats, cells);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::vector<CellStats> stats;
  for (size_t c = 0; c < cells.size(); ++c)
    stats.push_back(summarise(cells[c], runs[c], pats[cells[c].pattern].name));

  print_definitions(o);
  if (o.markdown) print_markdown(stats, pats);
  if (!o.csv.empty() && !write_csv(o.csv, stats, pats))
    std::fprintf(stderr, "breath_sweep: cannot write %s\n", o.csv.c_str());
  if (o.verbose) print_runs(cells, runs, pats);
  const int failed = print_verdict(stats, pats);
  std::printf("%zu analyses on %d threads in %.1f s.\n", cells.size() * o.seeds, o.threads,
              seconds);
  return o.check && failed > 0 ? 1 : 0;
}
