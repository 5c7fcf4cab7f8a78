#include "report/edf_export.h"

#include <edflib.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "report/edf_sample.h"
#include "test_util.h"

namespace breathcam {
namespace {

using test::edf_sample;
using test::edf_truth_ml;

/// A file as EDFlib's reader sees it.
struct EdfFile {
  std::unique_ptr<edf_hdr_struct> hdr = std::make_unique<edf_hdr_struct>();
  std::vector<double> volume_ml;             // physical samples of the first signal
  std::vector<std::vector<double>> signals;  // every signal's, in order (volume_ml first)
  std::vector<edf_annotation_struct> notes;  // onsets from the file's start, 100 ns
};

EdfFile read_edf(const std::string& path) {
  EdfFile f;
  if (edfopen_file_readonly(path.c_str(), f.hdr.get(), EDFLIB_READ_ALL_ANNOTATIONS) != 0) {
    ADD_FAILURE() << path << ": EDFlib cannot read it, error " << f.hdr->filetype;
    return f;
  }
  const int h = f.hdr->handle;
  for (int i = 0; i < f.hdr->edfsignals; ++i) {
    std::vector<double> v(static_cast<size_t>(f.hdr->signalparam[i].smp_in_file));
    const int n = edfread_physical_samples(h, i, static_cast<int>(v.size()), v.data());
    EXPECT_EQ(n, static_cast<int>(v.size())) << "signal " << i;
    f.signals.push_back(std::move(v));
  }
  if (!f.signals.empty()) f.volume_ml = f.signals[0];
  for (long long i = 0; i < f.hdr->annotations_in_file; ++i) {
    edf_annotation_struct a{};
    EXPECT_EQ(edf_get_annotation(h, static_cast<int>(i), &a), 0);
    f.notes.push_back(a);
  }
  edfclose_file(h);
  return f;
}

/// Bytes [offset, offset + width) of the file's fixed header.
std::string header_field(const std::string& path, size_t offset, size_t width) {
  return test::read_text(path).substr(offset, width);
}

// Onsets and durations are stored to EDFlib's 100 µs: at most half that off,
// plus the clamp of onsets before the first EDF sample (< 100 µs).
constexpr double kTimeTolS = 1e-4 + 1e-9;

TEST(EdfExport, SineCurveReadsBackSampleBySample) {
  test::TempDir dir;
  const auto s = edf_sample();
  const std::string path = dir / "out.edf";
  const EdfContents c = write_edf_plus(path, s.curve, s.breaths, s.alarms, s.options);
  // The curve's native 30 fps, 30 samples in each 1 s data record.
  EXPECT_DOUBLE_EQ(c.sample_rate_hz, 30);
  EXPECT_EQ(c.samples_per_record, 30);
  EXPECT_DOUBLE_EQ(c.t0_s, std::ceil(s.curve.front().t_s * 1e4) / 1e4);
  EXPECT_EQ(c.records, static_cast<long long>(std::ceil(c.curve_samples / 30.0)));
  EXPECT_GT(c.volume_ml.size(), c.curve_samples);  // the last record is padded

  const EdfFile f = read_edf(path);
  const edf_hdr_struct& h = *f.hdr;
  EXPECT_EQ(h.filetype, EDFLIB_FILETYPE_EDFPLUS);
  ASSERT_EQ(h.edfsignals, 1);
  const edf_param_struct& p = h.signalparam[0];
  EXPECT_STREQ(p.label, "Volume          ");
  EXPECT_STREQ(p.physdimension, "mL      ");
  EXPECT_EQ(p.smp_in_datarecord, 30);
  EXPECT_EQ(h.datarecord_duration, EDFLIB_TIME_DIMENSION);  // 1 s
  EXPECT_EQ(h.datarecords_in_file, c.records);
  EXPECT_EQ(h.file_duration, c.records * EDFLIB_TIME_DIMENSION);
  EXPECT_EQ(p.dig_min, -32768);
  EXPECT_EQ(p.dig_max, 32767);
  // The header holds the planned physical range exactly (8-character fields).
  EXPECT_NEAR(p.phys_min, c.physical_min_ml, 1e-9);
  EXPECT_NEAR(p.phys_max, c.physical_max_ml, 1e-9);
  EXPECT_LT(c.step_ml, 0.01);  // 16 bits over ~510 mL

  // Sample by sample: the resampled curve within half a quantisation step…
  ASSERT_EQ(f.volume_ml.size(), c.volume_ml.size());
  for (size_t k = 0; k < c.volume_ml.size(); ++k)
    ASSERT_NEAR(f.volume_ml[k], c.volume_ml[k], c.step_ml / 2 + 1e-9) << "sample " << k;
  // …and the analytic truth within linear interpolation's error, h²/8 · max|V''|
  // (h ≤ 3 frames, 0.1047 s, across the dropped frames), away from the gap.
  const double w = 2 * test::kEdfPi / test::kEdfPeriodS;
  const double interp_tol = 0.1047 * 0.1047 / 8 * test::kEdfAmplitudeMl * w * w;
  int checked = 0;
  for (size_t k = 0; k < c.curve_samples; ++k) {
    const double t = c.t0_s + static_cast<double>(k) / c.sample_rate_hz;
    if (t >= s.gap_start_s && t <= s.gap_end_s) continue;
    ASSERT_NEAR(f.volume_ml[k], edf_truth_ml(t), interp_tol + c.step_ml / 2) << "t " << t;
    ++checked;
  }
  EXPECT_GT(checked, 1700);
  // Padding holds the last sample's value.
  EXPECT_NEAR(f.volume_ml.back(), s.curve.back().volume_ml, c.step_ml / 2 + 1e-9);

  // Every annotation: breaths, the artefact, the gap, the padding, the alarms.
  const size_t expected = 2 * s.breaths.breaths.size() + 1 + 2 + s.alarms.size();
  ASSERT_EQ(c.annotations.size(), expected);
  ASSERT_EQ(f.notes.size(), expected);
  for (size_t i = 0; i < expected; ++i) {
    const EdfAnnotation& a = c.annotations[i];
    const edf_annotation_struct& n = f.notes[i];
    EXPECT_EQ(std::string(n.annotation), a.text) << i;
    EXPECT_NEAR(c.t0_s + static_cast<double>(n.onset) / EDFLIB_TIME_DIMENSION, a.t_s, kTimeTolS)
        << a.text << " " << i;
    if (a.duration_s) {
      EXPECT_NEAR(static_cast<double>(n.duration_l) / EDFLIB_TIME_DIMENSION, *a.duration_s, 1e-4)
          << a.text;
    } else {
      EXPECT_EQ(n.duration_l, -EDFLIB_TIME_DIMENSION) << a.text;  // EDFlib: "no duration"
    }
    if (i > 0) {
      EXPECT_GE(a.t_s, c.annotations[i - 1].t_s);
    }
  }
  const auto count = [&](const std::string& text) {
    return std::count_if(c.annotations.begin(), c.annotations.end(),
                         [&](const EdfAnnotation& a) { return a.text == text; });
  };
  EXPECT_EQ(count(kEdfInspiration), static_cast<long>(s.breaths.breaths.size()));
  EXPECT_EQ(count(kEdfExpiration), static_cast<long>(s.breaths.breaths.size()));
  EXPECT_EQ(count(kEdfMotionArtefact), 1);
  ASSERT_EQ(count(kEdfNoData), 2);  // dropped frames 100 and 101 are no gap
  const auto gap = std::find_if(c.annotations.begin(), c.annotations.end(),
                                [](const EdfAnnotation& a) { return a.text == kEdfNoData; });
  EXPECT_DOUBLE_EQ(gap->t_s, s.gap_start_s);
  EXPECT_DOUBLE_EQ(*gap->duration_s, s.gap_end_s - s.gap_start_s);
  const EdfAnnotation& first = c.annotations.front();
  EXPECT_EQ(first.text, kEdfInspiration);
  EXPECT_DOUBLE_EQ(first.t_s, 3);
  EXPECT_DOUBLE_EQ(*first.duration_s, 2);

  // Header text: the first curve sample was at 10:00:00.25 (UTC), the first EDF
  // sample < 100 µs later; the patient anonymous but for the code.
  const long long start_100ns = 2500000 + 1000 * std::llround((c.t0_s - s.curve.front().t_s) * 1e4);
  EXPECT_EQ(c.start_utc.rfind("2026-12-20T10:00:00.25", 0), 0u) << c.start_utc;
  EXPECT_EQ(h.startdate_year, 2026);
  EXPECT_EQ(h.startdate_month, 12);
  EXPECT_EQ(h.startdate_day, 20);
  EXPECT_EQ(h.starttime_hour, 10);
  EXPECT_EQ(h.starttime_minute, 0);
  EXPECT_EQ(h.starttime_second, start_100ns / EDFLIB_TIME_DIMENSION);
  EXPECT_EQ(h.starttime_subsecond, start_100ns % EDFLIB_TIME_DIMENSION);
  EXPECT_STREQ(h.patientcode, "P 07");  // stored as "P_07", EDF+'s space
  EXPECT_EQ(header_field(path, 8, 80).rfind("P_07 X X X ", 0), 0u);
  EXPECT_STREQ(h.patient_name, "X");
  EXPECT_STREQ(h.equipment, "breathcam");
  EXPECT_EQ(std::string(h.recording_additional).rfind("sessions/exp07", 0), 0u);
  // Written atomically: nothing left beside it.
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.str())) ++files;
  EXPECT_EQ(files, 1);
}

// The breaths analyse_breaths finds on the same curve all lie on the file.
TEST(EdfExport, ExportsTheBreathsTheAnalysisFinds) {
  test::TempDir dir;
  const auto s = edf_sample();
  const BreathSummary b = analyse_breaths(s.curve);
  ASSERT_GE(b.breaths.size(), 12u);
  write_edf_plus(dir / "analysed.edf", s.curve, b);
  const EdfFile f = read_edf(dir / "analysed.edf");
  std::vector<double> starts;
  for (const edf_annotation_struct& n : f.notes)
    if (std::string(n.annotation) == kEdfInspiration)
      starts.push_back(static_cast<double>(n.onset) / EDFLIB_TIME_DIMENSION);
  ASSERT_EQ(starts.size(), b.breaths.size());
  const double t0 = std::ceil(s.curve.front().t_s * 1e4) / 1e4;
  for (size_t i = 0; i < starts.size(); ++i)
    EXPECT_NEAR(t0 + starts[i], b.breaths[i].t_start_s, kTimeTolS);
}

// The sample curve's regions in closed form: thorax 0.6 V and abdomen 0.4 V
// of the sine; the patient's left 0.55 V + 20 cos(2πt/4) mL (a quarter period
// ahead of the sine's own share), the right the rest. Each sums to V exactly.
RegionalCurves sample_regions(const std::vector<VolumeSample>& curve) {
  RegionalCurves r;
  for (const VolumeSample& s : curve) {
    const double side = 20 * std::cos(2 * test::kEdfPi * s.t_s / test::kEdfPeriodS);
    r.thorax_ml.push_back(0.6 * s.volume_ml);
    r.abdomen_ml.push_back(0.4 * s.volume_ml);
    r.left_ml.push_back(0.55 * s.volume_ml + side);
    r.right_ml.push_back(0.45 * s.volume_ml - side);
  }
  return r;
}

TEST(EdfExport, RegionalCurvesAreSignalsAfterVolume) {
  test::TempDir dir;
  const auto s = edf_sample();
  const RegionalCurves regions = sample_regions(s.curve);
  const std::string path = dir / "regions.edf";
  const EdfContents c = write_edf_plus(path, s.curve, s.breaths, s.alarms, s.options, &regions);
  ASSERT_EQ(c.regions.size(), 4u);
  const char* const labels[] = {"Thorax", "Abdomen", "Left", "Right"};
  const EdfFile f = read_edf(path);
  ASSERT_EQ(f.hdr->edfsignals, 5);
  ASSERT_EQ(f.signals.size(), 5u);
  EXPECT_STREQ(f.hdr->signalparam[0].label, "Volume          ");
  for (size_t i = 0; i < 4; ++i) {
    SCOPED_TRACE(labels[i]);
    const EdfRegionSignal& r = c.regions[i];
    const edf_param_struct& p = f.hdr->signalparam[i + 1];
    EXPECT_EQ(r.label, labels[i]);
    EXPECT_EQ(std::string(p.label), r.label + std::string(16 - r.label.size(), ' '));
    EXPECT_STREQ(p.physdimension, "mL      ");
    EXPECT_EQ(p.smp_in_datarecord, c.samples_per_record);  // Volume's grid
    EXPECT_EQ(p.dig_min, -32768);
    EXPECT_EQ(p.dig_max, 32767);
    EXPECT_NEAR(p.phys_min, r.physical_min_ml, 1e-9);
    EXPECT_NEAR(p.phys_max, r.physical_max_ml, 1e-9);
    EXPECT_DOUBLE_EQ(r.step_ml, (r.physical_max_ml - r.physical_min_ml) / 65535);
    // Its own range, as Volume's: 1 % a side, rounded outward (to 0.001 mL
    // here, 8 characters of e.g. "1197.123").
    ASSERT_EQ(r.samples_ml.size(), c.volume_ml.size());
    const auto [lo, hi] = std::minmax_element(r.samples_ml.begin(), r.samples_ml.end());
    const double margin = 0.01 * (*hi - *lo);
    EXPECT_LE(r.physical_min_ml, *lo - margin);
    EXPECT_GE(r.physical_min_ml, *lo - margin - 1e-3);
    EXPECT_GE(r.physical_max_ml, *hi + margin);
    EXPECT_LE(r.physical_max_ml, *hi + margin + 1e-3);
    // Read back: the planned samples within half a step.
    ASSERT_EQ(f.signals[i + 1].size(), r.samples_ml.size());
    for (size_t k = 0; k < r.samples_ml.size(); ++k)
      ASSERT_NEAR(f.signals[i + 1][k], r.samples_ml[k], r.step_ml / 2 + 1e-9) << "sample " << k;
  }
  // Interpolated as Volume is: thorax and abdomen are 0.6 and 0.4 of Volume's
  // samples (padding included), the sides add up to them.
  const std::vector<double>&thorax = f.signals[1], &abdomen = f.signals[2], &left = f.signals[3],
        &right = f.signals[4];
  const double st = c.regions[0].step_ml, sa = c.regions[1].step_ml, sl = c.regions[2].step_ml,
               sr = c.regions[3].step_ml;
  for (size_t k = 0; k < c.volume_ml.size(); ++k) {
    ASSERT_NEAR(thorax[k], 0.6 * c.volume_ml[k], st / 2 + 1e-9) << "sample " << k;
    ASSERT_NEAR(abdomen[k], 0.4 * c.volume_ml[k], sa / 2 + 1e-9) << "sample " << k;
    ASSERT_NEAR(thorax[k] + abdomen[k], f.volume_ml[k], (st + sa + c.step_ml) / 2 + 1e-9) << k;
    ASSERT_NEAR(left[k] + right[k], f.volume_ml[k], (sl + sr + c.step_ml) / 2 + 1e-9) << k;
  }
  // The left side against its closed form, within linear interpolation's
  // error (h²/8 · max|L''|, h ≤ 3 frames) away from the gap.
  const double w = 2 * test::kEdfPi / test::kEdfPeriodS;
  const double tol = 0.1047 * 0.1047 / 8 * (0.55 * test::kEdfAmplitudeMl + 20) * w * w + sl / 2;
  for (size_t k = 0; k < c.curve_samples; ++k) {
    const double t = c.t0_s + static_cast<double>(k) / c.sample_rate_hz;
    if (t >= s.gap_start_s && t <= s.gap_end_s) continue;
    ASSERT_NEAR(left[k], 0.55 * edf_truth_ml(t) + 20 * std::cos(w * t), tol) << "t " << t;
  }
  // The annotations are the same as without regions.
  const EdfContents plain = plan_edf_plus(s.curve, s.breaths, s.alarms, s.options);
  ASSERT_EQ(f.notes.size(), plain.annotations.size());
  for (size_t i = 0; i < f.notes.size(); ++i)
    EXPECT_EQ(std::string(f.notes[i].annotation), plain.annotations[i].text);
  EXPECT_EQ(plain.regions.size(), 0u);
}

// Each regional signal has its own physical range: a region that is the whole
// curve gets Volume's, a flat one ±1 mL; thorax and abdomen only (a belt
// pair) give no Left and Right.
TEST(EdfExport, EachRegionHasItsOwnRange) {
  test::TempDir dir;
  std::vector<VolumeSample> curve;
  RegionalCurves r;
  for (int i = 0; i < 50; ++i) {
    curve.emplace_back(i / 10.0, 800 + 40 * std::sin(i * 0.4));
    r.thorax_ml.push_back(curve.back().volume_ml);
    r.abdomen_ml.push_back(5);
  }
  const EdfContents c = write_edf_plus(dir / "belt.edf", curve, {}, {}, {}, &r);
  ASSERT_EQ(c.regions.size(), 2u);
  EXPECT_DOUBLE_EQ(c.regions[0].physical_min_ml, c.physical_min_ml);
  EXPECT_DOUBLE_EQ(c.regions[0].physical_max_ml, c.physical_max_ml);
  EXPECT_DOUBLE_EQ(c.regions[1].physical_min_ml, 4);
  EXPECT_DOUBLE_EQ(c.regions[1].physical_max_ml, 6);
  const EdfFile f = read_edf(dir / "belt.edf");
  ASSERT_EQ(f.hdr->edfsignals, 3);
  EXPECT_STREQ(f.hdr->signalparam[2].label, "Abdomen         ");
  EXPECT_NEAR(f.hdr->signalparam[2].phys_min, 4, 1e-9);
  EXPECT_NEAR(f.hdr->signalparam[2].phys_max, 6, 1e-9);
  for (size_t k = 0; k < c.volume_ml.size(); ++k) {
    ASSERT_NEAR(f.signals[1][k], f.volume_ml[k], 1e-9) << k;  // the same range: the same digits
    ASSERT_NEAR(f.signals[2][k], 5, c.regions[1].step_ml / 2 + 1e-9) << k;
  }
  // No regions: the one signal, as before.
  EXPECT_EQ(write_edf_plus(dir / "none.edf", curve, {}, {}, {}, nullptr).regions.size(), 0u);
  EXPECT_EQ(read_edf(dir / "none.edf").hdr->edfsignals, 1);
}

TEST(EdfExport, RefusesRegionalCurvesThatDoNotMatchTheCurve) {
  test::TempDir dir;
  const std::vector<VolumeSample> curve = {{0, 1}, {0.5, 2}, {1, 3}};
  const RegionalCurves good = {{0.5, 1, 1.5}, {0.5, 1, 1.5}, {0.4, 1, 1.6}, {0.6, 1, 1.4}};
  EXPECT_EQ(plan_edf_plus(curve, {}, {}, {}, &good).regions.size(), 4u);
  RegionalCurves r = good;
  r.thorax_ml.pop_back();
  test::expect_error(
      [&] { plan_edf_plus(curve, {}, {}, {}, &r); },
      {"EDF+ export: regional curve thorax_ml has 2 values; the curve has 3 samples"});
  r = good;
  r.abdomen_ml.clear();
  test::expect_error([&] { plan_edf_plus(curve, {}, {}, {}, &r); },
                     {"regional curve abdomen_ml has 0 values"});
  r = good;
  r.right_ml.clear();  // a side without its partner
  test::expect_error([&] { plan_edf_plus(curve, {}, {}, {}, &r); },
                     {"regional curve right_ml has 0 values; the curve has 3 samples"});
  r = good;
  r.left_ml[2] = INFINITY;
  test::expect_error([&] { plan_edf_plus(curve, {}, {}, {}, &r); },
                     {"regional curve left_ml value 2 is not finite"});
  r = good;
  r.abdomen_ml[1] = NAN;
  const std::string path = dir / "bad.edf";
  test::expect_error([&] { write_edf_plus(path, curve, {}, {}, {}, &r); },
                     {path + ": regional curve abdomen_ml value 1 is not finite"});
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(EdfExport, SampleRateIsTheMedianRateInWholeSamplesPerRecord) {
  const auto rate = [](double fps, double record_s, double jitter_s = 0) {
    std::vector<VolumeSample> curve;
    for (int i = 0; i < 300; ++i)
      curve.emplace_back(i / fps + jitter_s * std::sin(i * 1.7), std::sin(i * 0.1));
    EdfOptions o;
    o.data_record_s = record_s;
    return plan_edf_plus(curve, {}, {}, o);
  };
  EXPECT_DOUBLE_EQ(rate(30, 1, 0.004).sample_rate_hz, 30);
  EXPECT_DOUBLE_EQ(rate(29.97, 1).sample_rate_hz, 30);
  EXPECT_DOUBLE_EQ(rate(6.2, 1).sample_rate_hz, 6);
  EXPECT_DOUBLE_EQ(rate(0.3, 1).sample_rate_hz, 1);  // at least a sample a record
  const EdfContents half = rate(15, 0.5);            // 7.5 samples a record → 8
  EXPECT_EQ(half.samples_per_record, 8);
  EXPECT_DOUBLE_EQ(half.sample_rate_hz, 16);
  EXPECT_DOUBLE_EQ(rate(15, 0.2).sample_rate_hz, 15);

  std::vector<VolumeSample> curve = {{0, 1}, {1, 2}, {2, 3}};
  EdfOptions o;
  o.sample_rate_hz = 25;
  const EdfContents c = plan_edf_plus(curve, {}, {}, o);
  EXPECT_EQ(c.samples_per_record, 25);
  EXPECT_EQ(c.curve_samples, 51u);  // 0…2 s inclusive
  EXPECT_EQ(c.records, 3);
  EXPECT_NEAR(c.volume_ml[10], 1.4, 1e-12);
  o.sample_rate_hz = 7.5;
  test::expect_error([&] { plan_edf_plus(curve, {}, {}, o); },
                     {"EDF+ export: ", "sample_rate_hz 7.5", "whole number of samples"});
  o.sample_rate_hz = 0;
  o.data_record_s = 0.123456;
  test::expect_error([&] { plan_edf_plus(curve, {}, {}, o); }, {"data_record_s", "10 µs"});
}

TEST(EdfExport, FlatCurveAndHeaderNumbersRoundTrip) {
  test::TempDir dir;
  // A flat curve (±1 mL range), then ranges whose bounds need every digit of
  // EDF's 8-character fields (EDFlib cuts rather than rounds them).
  for (const double offset : {500.0, -30000.015, -1234.5678, 0.001, 777.777, 30000.0, 1e6}) {
    std::vector<VolumeSample> curve;
    for (int i = 0; i < 40; ++i)
      curve.emplace_back(i / 10.0, offset + (offset == 500 ? 0 : 0.37 * std::sin(i * 0.3)));
    const std::string path = dir / "flat.edf";
    const EdfContents c = write_edf_plus(path, curve, {}, {});
    if (offset == 500) {
      EXPECT_DOUBLE_EQ(c.physical_min_ml, 499);
      EXPECT_DOUBLE_EQ(c.physical_max_ml, 501);
    }
    const EdfFile f = read_edf(path);
    ASSERT_EQ(f.hdr->edfsignals, 1);
    EXPECT_NEAR(f.hdr->signalparam[0].phys_min, c.physical_min_ml, 1e-9) << offset;
    EXPECT_NEAR(f.hdr->signalparam[0].phys_max, c.physical_max_ml, 1e-9) << offset;
    ASSERT_EQ(f.volume_ml.size(), c.volume_ml.size());
    for (size_t k = 0; k < c.volume_ml.size(); ++k)
      ASSERT_NEAR(f.volume_ml[k], c.volume_ml[k], c.step_ml / 2 + 1e-9 * std::abs(offset))
          << offset << " sample " << k;
    // Unknown start: 1985-01-01 00:00:00 at t_s = 0, no patient.
    EXPECT_EQ(f.hdr->startdate_year, 1985);
    EXPECT_EQ(f.hdr->starttime_second, 0);
    EXPECT_EQ(header_field(path, 8, 80), "X X X X" + std::string(73, ' '));
  }
}

TEST(EdfExport, RecordingTextKeepsItsFirst30Characters) {
  test::TempDir dir;
  EdfOptions o;
  o.recording = "sessions/2026-12-20/infant-07/exp03";  // 35 characters
  write_edf_plus(dir / "r.edf", {{0, 1}, {1, 2}}, {}, {}, o);
  EXPECT_EQ(
      header_field(dir / "r.edf", 88, 80),
      "Startdate 01-JAN-1985 X X breathcam sessions/2026-12-20/infant-07/" + std::string(14, ' '));
}

TEST(EdfExport, UnknownStartTimeKeepsTheCurvesClock) {
  test::TempDir dir;
  std::vector<VolumeSample> curve;
  for (int i = 0; i < 95; ++i) curve.emplace_back(3725.5 + i / 10.0, i);
  const EdfContents c = write_edf_plus(dir / "late.edf", curve, {}, {{3730, 1.5, "note"}});
  const EdfFile f = read_edf(dir / "late.edf");
  EXPECT_EQ(f.hdr->startdate_year, 1985);
  EXPECT_EQ(f.hdr->startdate_month, 1);
  EXPECT_EQ(f.hdr->startdate_day, 1);
  EXPECT_EQ(f.hdr->starttime_hour, 1);  // 3725.5 s = 01:02:05.5
  EXPECT_EQ(f.hdr->starttime_minute, 2);
  EXPECT_EQ(f.hdr->starttime_second, 5);
  EXPECT_EQ(f.hdr->starttime_subsecond, EDFLIB_TIME_DIMENSION / 2);
  ASSERT_EQ(f.notes.size(), 2u);  // the note, then the padding's "No data"
  EXPECT_EQ(std::string(f.notes[0].annotation), "note");
  EXPECT_EQ(f.notes[0].onset, 45 * EDFLIB_TIME_DIMENSION / 10);
  EXPECT_EQ(std::string(f.notes[1].annotation), kEdfNoData);
  EXPECT_DOUBLE_EQ(c.t0_s, 3725.5);
  EXPECT_EQ(c.start_utc, "1985-01-01T01:02:05.500Z");
}

TEST(EdfExport, RefusesBadCurvesWithClearMessages) {
  test::TempDir dir;
  const std::string path = dir / "bad.edf";
  test::expect_error([&] { write_edf_plus(path, {}, {}); }, {"the curve is empty"});
  test::expect_error(
      [&] {
        write_edf_plus(path, {{0, 1}}, {});
      },
      {path + ": the curve has 1 sample; EDF+ needs at least 2"});
  test::expect_error(
      [&] {
        write_edf_plus(path, {{0, 1}, {0, 2}}, {});
      },
      {"not strictly increasing at sample 1"});
  test::expect_error(
      [&] {
        write_edf_plus(path, {{0, 1}, {1, NAN}}, {});
      },
      {"sample 1 is not finite"});
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(EdfExport, UnwritablePathNamesTheFileAndTheReason) {
  test::TempDir dir;
  const std::string path = dir / "no-such-folder/out.edf";
  test::expect_error(
      [&] {
        write_edf_plus(path, {{0, 1}, {1, 2}}, {});
      },
      {path + ": cannot write: No such file or directory"});
  // An existing file is left as it was when the export fails.
  const std::string kept = dir / "kept.edf";
  test::write_text(kept, "old");
  test::expect_error([&] { write_edf_plus(kept, {{0, 1}}, {}); }, {"1 sample"});
  EXPECT_EQ(test::read_text(kept), "old");
}

TEST(EdfExport, RefusesAnnotationsItCannotStore) {
  // 4 Hz, one 1 s data record (10…11 s), padded after 10.5 s ("No data").
  const std::vector<VolumeSample> curve = {{10, 1}, {10.25, 2}, {10.5, 3}};
  const auto plan = [&](std::vector<EdfAnnotation> extra, EdfOptions o = {}) {
    return plan_edf_plus(curve, {}, extra, o);
  };
  EXPECT_EQ(plan({{10.9, std::nullopt, std::string(40, 'a')}}).annotations.size(), 2u);
  test::expect_error(
      [&] {
        plan({{10.2, std::nullopt, std::string(41, 'a')}});
      },
      {"text is 41 bytes; EDFlib keeps 40"});
  test::expect_error([&] { plan({{10.2, std::nullopt, ""}}); }, {"at 10.2 s: empty text"});
  test::expect_error([&] { plan({{10.2, std::nullopt, "a\tb"}}); }, {"control character"});
  test::expect_error(
      [&] {
        plan({{9.5, std::nullopt, "early"}});
      },
      {"\"early\" at 9.5 s is outside the file (10…11 s)"});
  test::expect_error([&] { plan({{11.5, std::nullopt, "late"}}); }, {"outside the file"});
  test::expect_error([&] { plan({{10.2, -1.0, "back"}}); }, {"duration -1 s is not ≥ 0"});
  std::vector<EdfAnnotation> many(63, EdfAnnotation{10.1, std::nullopt, "alarm"});
  EXPECT_EQ(plan(many).annotations.size(), 64u) << "with the padding's No data";
  many.push_back(many.back());
  test::expect_error([&] { plan(many); }, {"65 annotations are too many for 1 data record",
                                           "EDFlib stores at most 64 a record"});
  EdfOptions o;
  o.patient_name = "Zoë";
  test::expect_error([&] { plan({}, o); }, {"patient_name: EDF header text must be printable"});
  o = {};
  o.start_utc = "2026-02-30T10:00:00Z";
  test::expect_error([&] { plan({}, o); },
                     {"EdfOptions::start_utc \"2026-02-30T10:00:00Z\": not a UTC time"});
  o.start_utc = "2026-01-01T10:00:00";  // no zone
  test::expect_error([&] { plan({}, o); }, {"not a UTC time YYYY-MM-DDThh:mm:ss[.ffffff]Z"});
  o.start_utc = "2090-01-01T00:00:00Z";
  test::expect_error([&] { plan({}, o); },
                     {"puts the file's start in 2090; EDF dates run from 1985 to 2084"});
  o.start_utc = "1984-12-31T23:59:59.99995Z";  // the file starts 100 µs later: 1985
  EXPECT_EQ(plan({}, o).start_utc, "1985-01-01T00:00:00Z");
  o.start_utc = "1984-12-31T23:59:59Z";
  test::expect_error([&] { plan({}, o); }, {"in 1984"});
  test::expect_error(
      [&] {
        plan_edf_plus({{-5, 1}, {-4, 2}}, {});
      },
      {"the curve's clock puts the file's start in 1984"});
}

TEST(EdfExport, ManyAnnotationsSpreadOverAnnotationSignals) {
  test::TempDir dir;
  std::vector<VolumeSample> curve;
  for (int i = 0; i < 31; ++i) curve.emplace_back(i / 10.0, i);  // 0…3 s: 4 records at 10 Hz
  std::vector<EdfAnnotation> extra;
  for (int i = 0; i < 30; ++i) extra.push_back({i / 10.0, std::nullopt, "n" + std::to_string(i)});
  const EdfContents c = write_edf_plus(dir / "many.edf", curve, {}, extra);
  const EdfFile f = read_edf(dir / "many.edf");
  ASSERT_EQ(f.notes.size(), c.annotations.size());  // EDFlib would drop what did not fit
  for (size_t i = 0; i < f.notes.size(); ++i)
    EXPECT_EQ(std::string(f.notes[i].annotation), c.annotations[i].text);
}

}  // namespace
}  // namespace breathcam
