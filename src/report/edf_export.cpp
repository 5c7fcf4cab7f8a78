#include "report/edf_export.h"

#include <edflib.h>

#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "io/error.h"
#include "report/detail/utc_time.h"

namespace breathcam {

namespace {

constexpr double kTicksPerS = 1e4;  // EDFlib writes onsets and durations in 100 µs
constexpr int kDigitalMin = -32768, kDigitalMax = 32767;
constexpr int kMaxAnnotationBytes = 40;  // EDFlib 1.23 cuts longer texts
constexpr int kMaxAnnotationSignals = 64;
constexpr const char* kEquipment = "breathcam";

std::string fmt(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.6g", v);
  return s;
}

long long ticks(double s) {
  return std::llround(s * kTicksPerS);
}

// Time in 100 µs ticks since EDF's clipping date, 1985-01-01T00:00:00Z.
constexpr long long kDays1970To1985 = 15 * 365 + 4;
constexpr long long kTicksPerDay = 86400LL * 10000;
constexpr long long kUsPerTick = 100;

// The file's start (its first sample) in ticks since 1985, from the options;
// checks that EDF can hold its date.
long long file_start_ticks(const std::string& where, const EdfOptions& o, double t_first,
                           long long t0_ticks) {
  long long start = t0_ticks;  // unknown: 1985-01-01T00:00:00 at t_s = 0
  if (!o.start_utc.empty()) {
    const std::optional<std::int64_t> us = detail::parse_utc_us(o.start_utc);
    if (!us)
      fail(where, "EdfOptions::start_utc \"" + o.start_utc +
                      "\": not a UTC time YYYY-MM-DDThh:mm:ss[.ffffff]Z");
    const long long us_since_1985 = *us - kDays1970To1985 * kTicksPerDay * kUsPerTick;
    // start_utc is the curve's first sample's; the file starts < 100 µs later.
    start =
        static_cast<long long>(std::floor(static_cast<double>(us_since_1985) / kUsPerTick + 0.5)) +
        std::llround(static_cast<double>(t0_ticks) - t_first * kTicksPerS);
  }
  int y = 1984, m = 0, d = 0;
  if (start >= 0) detail::civil_from_days(kDays1970To1985 + start / kTicksPerDay, y, m, d);
  if (y < 1985 || y > 2084)
    fail(where, (o.start_utc.empty() ? std::string("the curve's clock")
                                     : "EdfOptions::start_utc \"" + o.start_utc + "\"") +
                    " puts the file's start in " + std::to_string(y) +
                    "; EDF dates run from 1985 to 2084");
  return start;
}

void check_header_text(const std::string& where, const std::string& value, const char* field) {
  for (unsigned char c : value)
    if (c < 32 || c > 126)
      fail(where, std::string("EdfOptions::") + field +
                      ": EDF header text must be printable ASCII (\"" + value + "\")");
}

// The number nearest v, at or beyond it (up: ≥ v; else ≤ v), that an 8-character
// EDF header field holds exactly, with as many decimals as fit. NaN if none does.
double header_number(double v, bool up) {
  for (int decimals = 7; decimals >= 0; --decimals) {
    const double scale = std::pow(10.0, decimals);
    const double r = (up ? std::ceil(v * scale - 1e-6) : std::floor(v * scale + 1e-6)) / scale;
    char s[64];
    std::snprintf(s, sizeof s, "%.*f", decimals, r);
    if (std::strlen(s) <= 8) {
      const double parsed = std::strtod(s, nullptr);
      if (up ? parsed >= v : parsed <= v) return parsed;
    }
  }
  return std::nan("");
}

void check_annotation(const std::string& where, const EdfAnnotation& a, double t_first,
                      double t_end) {
  const std::string what = "annotation \"" + a.text + "\" at " + fmt(a.t_s) + " s";
  if (a.text.empty()) fail(where, "annotation at " + fmt(a.t_s) + " s: empty text");
  if (a.text.size() > static_cast<size_t>(kMaxAnnotationBytes))
    fail(where, what + ": text is " + std::to_string(a.text.size()) + " bytes; EDFlib keeps " +
                    std::to_string(kMaxAnnotationBytes));
  for (unsigned char c : a.text)
    if (c < 32 || c == 127) fail(where, what + ": text has a control character");
  if (!std::isfinite(a.t_s) || a.t_s < t_first - 1e-9 || a.t_s > t_end + 1e-9)
    fail(where, what + " is outside the file (" + fmt(t_first) + "…" + fmt(t_end) + " s)");
  if (a.duration_s && !(std::isfinite(*a.duration_s) && *a.duration_s >= 0))
    fail(where, what + ": duration " + fmt(*a.duration_s) + " s is not ≥ 0");
}

// The regional curves the file holds, in signal order: thorax and abdomen,
// then left and right when either is given (RegionalCurves has both or
// neither; plan refuses one alone by its length).
struct RegionSeries {
  const char* label;  // the EDF signal's
  const char* field;  // RegionalCurves', for messages
  const std::vector<double>* values;
};
std::vector<RegionSeries> regional_series(const RegionalCurves* r) {
  if (!r) return {};
  std::vector<RegionSeries> s = {{"Thorax", "thorax_ml", &r->thorax_ml},
                                 {"Abdomen", "abdomen_ml", &r->abdomen_ml}};
  if (!r->left_ml.empty() || !r->right_ml.empty())
    s.insert(s.end(), {{"Left", "left_ml", &r->left_ml}, {"Right", "right_ml", &r->right_ml}});
  return s;
}

// One series on the grid: the value at each grid time, linear between the
// curve's samples (value(i): the series at curve sample i); after the curve's
// last sample (padding to a whole record), its last value.
template <class Value>
std::vector<double> resample(const std::vector<VolumeSample>& curve, const EdfContents& c,
                             size_t samples, const Value& value) {
  std::vector<double> out(samples);
  size_t j = 0;
  for (size_t k = 0; k < out.size(); ++k) {
    if (k >= c.curve_samples) {
      out[k] = value(curve.size() - 1);
      continue;
    }
    const double t = c.t0_s + static_cast<double>(k) / c.sample_rate_hz;
    while (j + 2 < curve.size() && curve[j + 1].t_s <= t) ++j;
    const double f = std::clamp((t - curve[j].t_s) / (curve[j + 1].t_s - curve[j].t_s), 0.0, 1.0);
    out[k] = value(j) + f * (value(j + 1) - value(j));
  }
  return out;
}

// A signal's physical range: its range widened by 1 % a side (±1 mL when
// flat), rounded outward to numbers EDF's 8-character fields hold; and the
// mL of one digital step.
void set_range(const std::string& where, const std::string& what,
               const std::vector<double>& samples, double& min, double& max, double& step) {
  const auto [lo_it, hi_it] = std::minmax_element(samples.begin(), samples.end());
  const double lo = *lo_it, hi = *hi_it;
  const double margin = hi > lo ? 0.01 * (hi - lo) : 1.0;
  min = header_number(lo - margin, false);
  max = header_number(hi + margin, true);
  if (!std::isfinite(min) || !std::isfinite(max))
    fail(where,
         what + " " + fmt(lo) + "…" + fmt(hi) + " mL do not fit EDF's 8-character header fields");
  step = (max - min) / (kDigitalMax - kDigitalMin);
}

EdfContents plan(const std::string& where, const std::vector<VolumeSample>& curve,
                 const BreathSummary& breaths, const std::vector<EdfAnnotation>& extra,
                 const EdfOptions& o, const RegionalCurves* regions) {
  if (curve.size() < 2)
    fail(where, curve.empty() ? "the curve is empty; EDF+ needs at least 2 samples"
                              : "the curve has 1 sample; EDF+ needs at least 2");
  std::vector<double> intervals;
  for (size_t i = 0; i < curve.size(); ++i) {
    const VolumeSample& s = curve[i];
    if (!std::isfinite(s.t_s) || !std::isfinite(s.volume_ml))
      fail(where, "curve sample " + std::to_string(i) + " is not finite");
    if (i > 0) {
      if (!(s.t_s > curve[i - 1].t_s))
        fail(where, "curve t_s not strictly increasing at sample " + std::to_string(i) + " (" +
                        fmt(s.t_s) + " s)");
      intervals.push_back(s.t_s - curve[i - 1].t_s);
    }
  }
  const std::vector<RegionSeries> region_series = regional_series(regions);
  for (const RegionSeries& r : region_series) {
    if (r.values->size() != curve.size())
      fail(where, std::string("regional curve ") + r.field + " has " +
                      std::to_string(r.values->size()) + " values; the curve has " +
                      std::to_string(curve.size()) + " samples");
    for (size_t i = 0; i < r.values->size(); ++i)
      if (!std::isfinite((*r.values)[i]))
        fail(where, std::string("regional curve ") + r.field + " value " + std::to_string(i) +
                        " is not finite");
  }
  std::vector<double> sorted = intervals;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median_dt = sorted[sorted.size() / 2];

  EdfContents c;
  const double R = o.data_record_s;
  if (!(R >= 0.001 && R <= 60) || std::abs(R * 1e5 - std::round(R * 1e5)) > 1e-6)
    fail(where, "EdfOptions::data_record_s " + fmt(R) + " must be 0.001–60 s, a multiple of 10 µs");
  c.data_record_s = std::round(R * 1e5) / 1e5;
  if (o.sample_rate_hz > 0) {
    const double n = o.sample_rate_hz * c.data_record_s;
    if (std::abs(n - std::round(n)) > 1e-6 * std::max(1.0, n) || std::round(n) < 1)
      fail(where, "EdfOptions::sample_rate_hz " + fmt(o.sample_rate_hz) + " × data_record_s " +
                      fmt(c.data_record_s) + " s is not a whole number of samples");
    c.samples_per_record = static_cast<int>(std::round(n));
  } else if (o.sample_rate_hz == 0) {
    c.samples_per_record =
        static_cast<int>(std::max(1.0, std::round(std::min(1e7, c.data_record_s / median_dt))));
  } else {
    fail(where, "EdfOptions::sample_rate_hz " + fmt(o.sample_rate_hz) + " is negative");
  }
  c.sample_rate_hz = c.samples_per_record / c.data_record_s;

  const double t_first = curve.front().t_s, t_last = curve.back().t_s;
  const long long t0_ticks = static_cast<long long>(std::ceil(t_first * kTicksPerS - 1e-6));
  c.t0_s = static_cast<double>(t0_ticks) / kTicksPerS;
  if (c.t0_s > t_last) fail(where, "the curve spans less than 100 µs");
  const double covered = std::floor((t_last - c.t0_s) * c.sample_rate_hz + 1e-9) + 1;
  if (covered > 1e8)
    fail(where, "the curve would be " + fmt(covered) + " EDF samples; at most 1e8 are written");
  c.curve_samples = static_cast<size_t>(covered);
  c.records = static_cast<long long>((c.curve_samples + c.samples_per_record - 1) /
                                     static_cast<size_t>(c.samples_per_record));
  const size_t samples = static_cast<size_t>(c.records) * static_cast<size_t>(c.samples_per_record);
  c.volume_ml = resample(curve, c, samples, [&](size_t i) { return curve[i].volume_ml; });
  set_range(where, "the curve's volumes", c.volume_ml, c.physical_min_ml, c.physical_max_ml,
            c.step_ml);
  for (const RegionSeries& r : region_series) {
    EdfRegionSignal sig;
    sig.label = r.label;
    sig.samples_ml = resample(curve, c, samples, [&](size_t i) { return (*r.values)[i]; });
    set_range(where, std::string("the ") + r.label + " curve's volumes", sig.samples_ml,
              sig.physical_min_ml, sig.physical_max_ml, sig.step_ml);
    c.regions.push_back(std::move(sig));
  }

  for (const BreathEvent& e : breaths.breaths) {
    c.annotations.push_back({e.t_start_s, e.t_peak_s - e.t_start_s, kEdfInspiration});
    c.annotations.push_back({e.t_peak_s, e.t_end_s - e.t_peak_s, kEdfExpiration});
  }
  for (double t : breaths.artefacts_s)
    c.annotations.push_back({t, std::nullopt, kEdfMotionArtefact});
  const double min_gap = std::max(o.min_gap_s, 2.5 * median_dt);
  for (size_t i = 0; i < intervals.size(); ++i)
    if (intervals[i] > min_gap) c.annotations.push_back({curve[i].t_s, intervals[i], kEdfNoData});
  const double t_end = c.t0_s + static_cast<double>(c.records) * c.data_record_s;
  if (c.volume_ml.size() > c.curve_samples)
    c.annotations.push_back({t_last, t_end - t_last, kEdfNoData});
  c.annotations.insert(c.annotations.end(), extra.begin(), extra.end());
  for (const EdfAnnotation& a : c.annotations) check_annotation(where, a, t_first, t_end);
  std::stable_sort(c.annotations.begin(), c.annotations.end(),
                   [](const EdfAnnotation& a, const EdfAnnotation& b) { return a.t_s < b.t_s; });
  // EDFlib stores as many annotations a data record as the file has annotation signals.
  if (static_cast<long long>(c.annotations.size()) > kMaxAnnotationSignals * c.records)
    fail(where, std::to_string(c.annotations.size()) + " annotations are too many for " +
                    std::to_string(c.records) + " data record(s): EDFlib stores at most " +
                    std::to_string(kMaxAnnotationSignals) + " a record");

  check_header_text(where, o.patient_code, "patient_code");
  check_header_text(where, o.patient_name, "patient_name");
  check_header_text(where, o.recording, "recording");
  const long long start = file_start_ticks(where, o, t_first, t0_ticks);
  c.start_utc = detail::format_utc_us((start + kDays1970To1985 * kTicksPerDay) * kUsPerTick);
  return c;
}

const char* edflib_error(int code) {
  switch (code) {
    case EDFLIB_MALLOC_ERROR:
      return "out of memory";
    case EDFLIB_NO_SUCH_FILE_OR_DIRECTORY:
      return "cannot create the file";
    case EDFLIB_MAXFILES_REACHED:
      return "EDFlib has too many files open";
    case EDFLIB_FILE_ALREADY_OPENED:
      return "the file is already open in EDFlib";
    default:
      return "EDFlib error";
  }
}

std::mutex edflib_mutex;  // EDFlib's table of open files is not thread-safe

}  // namespace

EdfContents plan_edf_plus(const std::vector<VolumeSample>& curve, const BreathSummary& breaths,
                          const std::vector<EdfAnnotation>& extra, const EdfOptions& options,
                          const RegionalCurves* regions) {
  return plan("EDF+ export", curve, breaths, extra, options, regions);
}

EdfContents write_edf_plus(const std::string& path, const std::vector<VolumeSample>& curve,
                           const BreathSummary& breaths, const std::vector<EdfAnnotation>& extra,
                           const EdfOptions& o, const RegionalCurves* regions) {
  const EdfContents c = plan(path, curve, breaths, extra, o, regions);
  const long long file_start =
      file_start_ticks(path, o, curve.front().t_s, std::llround(c.t0_s * kTicksPerS));
  int y = 0, mo = 0, d = 0;
  detail::civil_from_days(kDays1970To1985 + file_start / kTicksPerDay, y, mo, d);
  const long long day_s = file_start % kTicksPerDay / static_cast<long long>(kTicksPerS);
  const int sub_ticks = static_cast<int>(file_start % static_cast<long long>(kTicksPerS));

  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  std::lock_guard<std::mutex> lock(edflib_mutex);
  errno = 0;
  const int h = edfopen_file_writeonly(tmp.c_str(), EDFLIB_FILETYPE_EDFPLUS,
                                       1 + static_cast<int>(c.regions.size()));
  if (h < 0)
    fail(path, std::string("cannot write: ") + (errno ? std::strerror(errno) : edflib_error(h)));
  bool open = true;
  const auto abandon = [&](const std::string& what) {
    if (open) edfclose_file(h);
    std::remove(tmp.c_str());
    fail(path, what);
  };
  const auto check = [&](int rc, const char* what) {
    if (rc != 0) abandon(std::string("EDFlib refused the ") + what);
  };
  const int annotation_signals = static_cast<int>(std::max<long long>(
      1, (static_cast<long long>(c.annotations.size()) + c.records - 1) / c.records));
  check(edf_set_number_of_annotation_signals(h, annotation_signals), "annotation signal count");
  check(edf_set_datarecord_duration(h, static_cast<int>(std::llround(c.data_record_s * 1e5))),
        "data record duration");
  // The signals in the file's order: Volume, then the regions.
  struct Signal {
    const char* label;
    const std::vector<double>* samples;
    double min, max, step;
  };
  std::vector<Signal> signals = {
      {"Volume", &c.volume_ml, c.physical_min_ml, c.physical_max_ml, c.step_ml}};
  for (const EdfRegionSignal& r : c.regions)
    signals.push_back(
        {r.label.c_str(), &r.samples_ml, r.physical_min_ml, r.physical_max_ml, r.step_ml});
  for (int i = 0; i < static_cast<int>(signals.size()); ++i) {
    const Signal& sig = signals[static_cast<size_t>(i)];
    check(edf_set_samplefrequency(h, i, c.samples_per_record), "samples per record");
    // EDFlib prints header numbers cut (not rounded) to 8 characters: nudged
    // away from zero, the printed text is the exact decimal planned.
    check(edf_set_physical_minimum(h, i, sig.min * (1 + 1e-11)), "physical minimum");
    check(edf_set_physical_maximum(h, i, sig.max * (1 + 1e-11)), "physical maximum");
    check(edf_set_digital_minimum(h, i, kDigitalMin), "digital minimum");
    check(edf_set_digital_maximum(h, i, kDigitalMax), "digital maximum");
    check(edf_set_label(h, i, sig.label), "label");
    check(edf_set_physical_dimension(h, i, "mL"), "physical dimension");
    check(edf_set_transducer(h, i, "depth cameras"), "transducer");
  }
  check(edf_set_startdatetime(h, y, mo, d, static_cast<int>(day_s / 3600),
                              static_cast<int>(day_s / 60 % 60), static_cast<int>(day_s % 60)),
        "start date and time");
  check(edf_set_subsecond_starttime(h, sub_ticks * 1000), "start time's fraction");
  if (!o.patient_code.empty())
    check(edf_set_patientcode(h, o.patient_code.c_str()), "patient code");
  if (!o.patient_name.empty())
    check(edf_set_patientname(h, o.patient_name.c_str()), "patient name");
  check(edf_set_equipment(h, kEquipment), "equipment");
  if (!o.recording.empty())
    check(edf_set_recording_additional(h, o.recording.c_str()), "recording text");

  std::vector<short> record(static_cast<size_t>(c.samples_per_record));
  // A data record holds each signal's samples in turn, in signal order.
  for (long long r = 0; r < c.records; ++r)
    for (const Signal& sig : signals) {
      for (size_t i = 0; i < record.size(); ++i) {
        const double v = (*sig.samples)[static_cast<size_t>(r) * record.size() + i];
        const long k = std::lround((v - sig.min) / sig.step);
        record[i] = static_cast<short>(std::clamp<long>(k + kDigitalMin, kDigitalMin, kDigitalMax));
      }
      if (edfwrite_digital_short_samples(h, record.data()) != 0)
        abandon("write failed (disk full?)");
    }
  for (const EdfAnnotation& a : c.annotations) {
    const long long onset = std::max(0LL, ticks(a.t_s - c.t0_s));
    const long long duration = a.duration_s ? ticks(*a.duration_s) : -1;
    if (edfwrite_annotation_utf8(h, onset, duration, a.text.c_str()) != 0)
      abandon("EDFlib refused annotation \"" + a.text + "\"");
  }
  open = false;
  if (edfclose_file(h) != 0) abandon("write failed while closing (disk full?)");
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) abandon("cannot rename temporary file into place: " + ec.message());
  return c;
}

}  // namespace breathcam
