#pragma once
/// EDF+ export (issue 16): a volume-time curve and its breaths as one EDF+
/// file (edfplus.info) that EDFbrowser, MNE-Python and sleep/EEG software open.
/// Written with Debian's EDFlib; docs/exports.md says what the file holds.
///
/// The file holds the signal "Volume" in mL, on a uniform grid (EDF needs a
/// fixed rate; camera frames jitter and drop), 16-bit; with regional curves
/// (issue 17) "Thorax", "Abdomen" and, when given, "Left", "Right" after it,
/// on the same grid; and EDF+ annotations:
///   "Inspiration"     at each breath's t_start_s, lasting until t_peak_s;
///   "Expiration"      at each breath's t_peak_s, lasting until t_end_s;
///   "Motion artefact" at each BreathSummary::artefacts_s (an instant);
///   "No data"         over each gap between curve samples (the signal bridges
///                     it with a straight line) and over the padding after the
///                     curve's last sample that fills the last data record;
///   then the caller's own (alarms, notes).
#include <optional>
#include <string>
#include <vector>

#include "breath/breath_analysis.h"
#include "breath/regional_breaths.h"
#include "io/types.h"

namespace breathcam {

/// The annotation texts write_edf_plus gives the breaths, artefacts and gaps.
inline constexpr const char* kEdfInspiration = "Inspiration";
inline constexpr const char* kEdfExpiration = "Expiration";
inline constexpr const char* kEdfMotionArtefact = "Motion artefact";
inline constexpr const char* kEdfNoData = "No data";

struct EdfOptions {
  /// EDF+ patient identification subfields (code, name; sex and birthdate are
  /// always "X", unknown). Empty: "X". Anonymous by default. Printable ASCII;
  /// EDF+ turns spaces into '_'.
  std::string patient_code;
  std::string patient_name;
  /// Free text at the end of the EDF+ recording identification, e.g. the
  /// session path. Printable ASCII; EDFlib keeps the first 30 characters.
  std::string recording;
  /// Wall-clock time of the curve's first sample, UTC, as FhirOptions::start_utc
  /// ("YYYY-MM-DDThh:mm:ss[.ffffff]Z"); EDF holds years 1985–2084, to 100 µs.
  /// Empty (the default): unknown, and t_s = 0 is taken as 1985-01-01T00:00:00,
  /// EDF's clipping date, the convention for an unknown or anonymised date; a
  /// viewer's clock time then reads the curve's own t_s.
  std::string start_utc;
  /// Duration of one EDF data record, s: 0.001–60, a multiple of 10 µs.
  double data_record_s = 1;
  /// The EDF signal's sample rate, Hz; × data_record_s must be a whole number.
  /// 0 (the default): the curve's median sample rate (1 / median interval),
  /// rounded to the nearest whole number of samples per data record (with
  /// 1 s records, to whole Hz: 30 fps → 30 Hz, 29.97 → 30, 6.2 → 6), at least
  /// one. Linear interpolation at about the native rate neither invents nor
  /// loses detail a breath (< 2 Hz) has.
  double sample_rate_hz = 0;
  /// An interval between curve samples is a gap ("No data") when it exceeds
  /// both this and 2.5 median intervals (a dropped frame or two is not).
  double min_gap_s = 0.25;
};

/// An annotation of the caller's (an alarm, a note), on the curve's clock.
struct EdfAnnotation {
  double t_s = 0;                    ///< onset, on the VolumeSample::t_s clock
  std::optional<double> duration_s;  ///< none: an instant
  /// UTF-8, 1–40 bytes (EDFlib's limit), no control characters.
  std::string text;
};

/// A regional signal after Volume, on Volume's grid, resampled and ranged as
/// Volume is: its own physical range, so that each region keeps 16 bits.
struct EdfRegionSignal {
  std::string label;  ///< "Thorax", "Abdomen", "Left" or "Right"
  /// EdfContents::volume_ml's grid: interpolated alike, padded with the last value.
  std::vector<double> samples_ml;
  double physical_min_ml = 0, physical_max_ml = 0;
  double step_ml = 0;  ///< (max − min) / 65535
};

/// What the file holds, on the curve's clock; write_edf_plus returns it.
struct EdfContents {
  /// Sample k of the signal is at t0_s + k / sample_rate_hz. t0_s is the
  /// curve's first sample time rounded up to 100 µs (EDFlib's time
  /// resolution), so that no sample is extrapolated.
  double t0_s = 0;
  /// Wall-clock time of that first EDF sample, as the header holds it
  /// (UTC, to 100 µs; 1985-01-01… when EdfOptions::start_utc is empty).
  std::string start_utc;
  double sample_rate_hz = 0;
  int samples_per_record = 0;
  long long records = 0;
  double data_record_s = 0;
  /// The signal, mL: records × samples_per_record values linearly
  /// interpolated from the curve; those after its last sample (padding to a
  /// whole record) hold its last value.
  std::vector<double> volume_ml;
  /// How many of volume_ml are the curve's (the rest is padding).
  size_t curve_samples = 0;
  /// The EDF physical range, mL, of the digital range −32768…32767: the
  /// signal's range widened by 1 % a side (±1 mL for a flat curve), rounded
  /// outward to numbers that EDF's 8-character header fields hold exactly.
  double physical_min_ml = 0, physical_max_ml = 0;
  /// mL per digital step: (max − min) / 65535. Each sample is stored rounded
  /// to the nearest step (at most half a step off).
  double step_ml = 0;
  /// The regional signals, in the file's order after Volume: Thorax, Abdomen,
  /// then Left, Right when the curves have them. Empty without regions.
  std::vector<EdfRegionSignal> regions;
  /// Every annotation in the file, in onset order (ties: the analysis's, the
  /// gaps', then the caller's, each in their order).
  std::vector<EdfAnnotation> annotations;
};

/// Checks the inputs and works out the file's contents (no file is written).
/// curve: ≥ 2 samples, t_s strictly increasing, all finite; each sample's
/// value at t_s (VolumeSample::taps are not used). Every annotation's onset
/// must lie on the file (from the curve's first sample to the file's end);
/// a duration may run past it. regions: none (nullptr), or the curve's
/// regional curves, one finite value a curve sample (thorax and abdomen; left
/// and right both or neither). Throws Error("EDF+ export: <what>") on bad input.
EdfContents plan_edf_plus(const std::vector<VolumeSample>& curve, const BreathSummary& breaths,
                          const std::vector<EdfAnnotation>& extra = {},
                          const EdfOptions& options = {}, const RegionalCurves* regions = nullptr);

/// Writes plan_edf_plus's contents to `path` as EDF+ (continuous, "EDF+C"),
/// atomically (a temporary file beside it, renamed over it), and returns
/// them. Onsets and durations are stored to EDFlib's 100 µs. Throws Error
/// naming the path, on bad input as plan_edf_plus ("out.edf: the curve has
/// 1 sample; …") and on failure ("out.edf: cannot write: Permission denied").
/// Safe to call from several threads (EDFlib's file table is guarded).
EdfContents write_edf_plus(const std::string& path, const std::vector<VolumeSample>& curve,
                           const BreathSummary& breaths,
                           const std::vector<EdfAnnotation>& extra = {},
                           const EdfOptions& options = {}, const RegionalCurves* regions = nullptr);

}  // namespace breathcam
