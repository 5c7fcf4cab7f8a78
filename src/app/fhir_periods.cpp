#include "app/fhir_periods.h"

#include <algorithm>

#include "app/breath_summary.h"

namespace breathcam::app {

void add_fhir_period_flags(CLI::App* cmd, FhirPeriodFlags& f) {
  CLI::Option* dir = cmd->add_option(
      "--fhir-dir", f.dir,
      "Every --fhir-every seconds, the figures of that stretch as a FHIR R4 Bundle of "
      "Observations in this folder: BED-000001.json, … (breathcam-… without --bed; "
      "docs/fhir.md)");
  cmd->add_option("--fhir-every", f.every_s, "--fhir-dir: one bundle per this much stream time, s")
      ->capture_default_str()
      ->check(CLI::Range(10.0, 86400.0))
      ->needs(dir);
  cmd->add_option("--fhir-patient", f.patient,
                  "The Observations' subject, a FHIR reference such as Patient/123 (none by "
                  "default)")
      ->needs(dir);
}

namespace {

FhirFolder open_folder(const FhirPeriodFlags& f, const std::string& prefix) {
  FhirOptions o;
  o.patient_reference = f.patient;
  check_fhir_options(o);
  return FhirFolder(f.dir, prefix);
}

}  // namespace

FhirPeriods::FhirPeriods(const FhirPeriodFlags& flags, const std::string& prefix)
    : flags_(flags), folder_(open_folder(flags, prefix)) {}

std::string FhirPeriods::sample(double t_s, const BreathMonitor& monitor,
                                const ReportContext& context, bool live) {
  if (!from_) from_ = monitor.curve().empty() ? t_s : monitor.curve().front().t_s;
  if (t_s - *from_ < flags_.every_s) return "";
  const double span = t_s - *from_;
  from_ = t_s;
  return write(span, monitor, context, live);
}

std::string FhirPeriods::finish(const BreathMonitor& monitor, const ReportContext& context,
                                bool live) {
  if (!from_ || monitor.curve().empty()) return "";
  const double t = monitor.curve().back().t_s, span = t - *from_;
  if (span < 0.5 * flags_.every_s) return "";
  from_ = t;
  return write(span, monitor, context, live);
}

std::string FhirPeriods::write(double span_s, const BreathMonitor& monitor, ReportContext context,
                               bool live) {
  const BreathSummary b = monitor.analyse_recent(span_s);
  std::vector<VolumeSample> stretch;
  for (const VolumeSample& s : monitor.curve())
    if (s.t_s >= monitor.curve().back().t_s - span_s) stretch.push_back(s);
  context.duration_s = span_s;
  context.volume_rate_hz = rate_hz(stretch);
  FhirOptions o;
  o.patient_reference = flags_.patient;
  return folder_.write(context, b, o, live);
}

}  // namespace breathcam::app
