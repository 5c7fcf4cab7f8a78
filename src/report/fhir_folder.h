#pragma once
/// FHIR bundles written one after another into a folder, as a live monitor
/// makes them (`monitor --fhir-dir`): PREFIX-000001.json, PREFIX-000002.json,
/// … A folder that an interface engine or a FHIR client watches takes each
/// file as it appears; each is written whole (a temporary file renamed) and
/// numbered on from the highest number already there, so that a restarted
/// monitor never overwrites one.
#include <string>

#include "breath/breath_analysis.h"
#include "report/fhir_bundle.h"
#include "report/report_json.h"

namespace breathcam {

class FhirFolder {
 public:
  /// Creates `dir` if needed; throws Error when it cannot be written. `prefix`:
  /// 1–64 of A–Z a–z 0–9 . _ - (a bed ID).
  FhirFolder(const std::string& dir, const std::string& prefix);
  /// Writes the next bundle (fhir_bundle_json); returns its path. Issued
  /// now (options.issued_utc). ends_now: the period the figures cover
  /// ended now, a live stream's, so its effective period is the last
  /// context.duration_s seconds (options.start_utc); otherwise it keeps
  /// options.start_utc as given (none: a replay, whose wall-clock time is
  /// unknown).
  std::string write(const ReportContext& context, const BreathSummary& breaths, FhirOptions options,
                    bool ends_now);
  /// The number the next bundle gets.
  long long next() const { return next_; }

 private:
  std::string dir_, prefix_;
  long long next_ = 1;
};

}  // namespace breathcam
