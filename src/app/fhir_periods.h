#pragma once
// monitor --fhir-dir: the monitor's figures as a FHIR R4 Bundle (docs/fhir.md)
// every --fhir-every seconds of stream time, each the analysis of that
// stretch of the curve, numbered files in a folder (report/fhir_folder.h).
#include <CLI/CLI.hpp>

#include <memory>
#include <optional>
#include <string>

#include "breath/breath_monitor.h"
#include "report/fhir_folder.h"
#include "report/report_json.h"

namespace breathcam::app {

struct FhirPeriodFlags {
  std::string dir;      ///< --fhir-dir DIR; empty: none
  std::string patient;  ///< --fhir-patient REF
  double every_s = 60;  ///< --fhir-every S
};

void add_fhir_period_flags(CLI::App* cmd, FhirPeriodFlags& flags);

class FhirPeriods {
 public:
  /// Checks the flags and opens the folder (throws Error); files are named
  /// PREFIX-NNNNNN.json.
  FhirPeriods(const FhirPeriodFlags& flags, const std::string& prefix);
  /// After the monitor took a sample at t_s: when a period is complete, its
  /// bundle is written. `context`: the session, method and cameras (its
  /// duration and rate are the period's). live: frames arrive as they are
  /// captured, so the period ended now (its wall-clock time is known).
  /// Returns the file written, or "".
  std::string sample(double t_s, const BreathMonitor& monitor, const ReportContext& context,
                     bool live);
  /// End of the stream: the last stretch, when it is at least half a period.
  std::string finish(const BreathMonitor& monitor, const ReportContext& context, bool live);
  const std::string& dir() const { return flags_.dir; }
  long long next() const { return folder_.next(); }

 private:
  std::string write(double span_s, const BreathMonitor& monitor, ReportContext context, bool live);
  FhirPeriodFlags flags_;
  FhirFolder folder_;
  std::optional<double> from_;  // the period's start, stream s
};

}  // namespace breathcam::app
