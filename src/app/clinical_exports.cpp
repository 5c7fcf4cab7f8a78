#include "app/clinical_exports.h"

#include <cstdio>

#include "report/fhir_bundle.h"

namespace breathcam::app {

namespace {

FhirOptions fhir_options(const ExportFlags& f) {
  FhirOptions o;
  o.patient_reference = f.fhir_patient;
  o.start_utc = f.fhir_start;
  return o;
}

}  // namespace

void add_export_flags(CLI::App* cmd, ExportFlags& f) {
  CLI::Option* fhir =
      cmd->add_option("--fhir", f.fhir,
                      "Also write the report as a FHIR R4 Bundle of Observations (RR, Vt, IT, TE, "
                      "I:E, minute volume; docs/fhir.md)");
  cmd->add_option("--fhir-patient", f.fhir_patient,
                  "The Observations' subject, a FHIR reference such as Patient/123 (none by "
                  "default)")
      ->needs(fhir);
  cmd->add_option("--fhir-start", f.fhir_start,
                  "UTC time of the curve's first sample, YYYY-MM-DDThh:mm:ssZ: the Observations' "
                  "effective period (left out by default: sessions keep no wall-clock time)")
      ->needs(fhir);
}

void check_export_flags(const ExportFlags& f) {
  if (!f.fhir.empty()) check_fhir_options(fhir_options(f));
}

void write_exports(const ExportFlags& f, const ReportContext& context,
                   const BreathSummary& breaths) {
  if (f.fhir.empty()) return;
  write_fhir_bundle(f.fhir, context, breaths, fhir_options(f));
  std::printf("wrote %s (FHIR R4 Bundle)\n", f.fhir.c_str());
}

}  // namespace breathcam::app
