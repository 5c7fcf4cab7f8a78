#include "app/clinical_exports.h"

#include <cstdio>
#include <filesystem>

#include "io/error.h"
#include "report/edf_export.h"
#include "report/fhir_bundle.h"

namespace breathcam::app {

namespace {

FhirOptions fhir_options(const ExportFlags& f) {
  FhirOptions o;
  o.patient_reference = f.fhir_patient;
  o.start_utc = f.start_utc;
  return o;
}

}  // namespace

void add_export_flags(CLI::App* cmd, ExportFlags& f) {
  CLI::Option* fhir = cmd->add_option("--fhir", f.fhir,
                                      "Also write the report as a FHIR R4 Bundle of Observations "
                                      "(RR, Vt, IT, TE, I:E, minute volume; with regions the "
                                      "thorax's and left side's share of Vt and the "
                                      "thoraco-abdominal phase angle; docs/fhir.md)");
  cmd->add_option("--fhir-patient", f.fhir_patient,
                  "The Observations' subject, a FHIR reference such as Patient/123 (none by "
                  "default)")
      ->needs(fhir);
  cmd->add_option(
      "--edf", f.edf,
      "Also write the volume curve (with regions, its thorax, abdomen, left and right curves) "
      "and its breaths as EDF+ (EDFbrowser, MNE; docs/exports.md)");
  cmd->add_option("--start-utc", f.start_utc,
                  "UTC time of the curve's first sample, YYYY-MM-DDThh:mm:ssZ: the FHIR "
                  "Observations' effective period and the EDF+ start (unknown by default: "
                  "sessions keep no wall-clock time)");
}

std::string edf_recording_name(const std::string& label) {
  std::string r;
  for (char c : std::filesystem::path(label).filename().string())
    if (r.size() < 30) r += c >= 0x20 && c < 0x7f ? c : '_';
  return r;
}

void check_export_flags(const ExportFlags& f) {
  if (!f.start_utc.empty()) {
    if (f.fhir.empty() && f.edf.empty()) throw Error("--start-utc needs --fhir or --edf");
    FhirOptions o;
    o.start_utc = f.start_utc;
    try {
      check_fhir_options(o);
    } catch (const Error&) {
      throw Error("--start-utc \"" + f.start_utc +
                  "\": not a UTC time YYYY-MM-DDThh:mm:ss[.ffffff]Z (a real date, from 1970)");
    }
  }
  if (!f.fhir.empty()) check_fhir_options(fhir_options(f));
}

void write_exports(const ExportFlags& f, const ReportContext& context,
                   const std::vector<VolumeSample>& curve, const BreathSummary& breaths,
                   const RegionalCurves& regions) {
  if (!f.fhir.empty()) {
    write_fhir_bundle(f.fhir, context, breaths, fhir_options(f));
    std::printf("wrote %s (FHIR R4 Bundle)\n", f.fhir.c_str());
  }
  if (!f.edf.empty()) {
    EdfOptions o;
    o.start_utc = f.start_utc;
    o.recording = edf_recording_name(context.session);
    // Empty regional curves: none (a curve's thorax and abdomen come together).
    const bool with_regions = !regions.thorax_ml.empty() || !regions.abdomen_ml.empty();
    const EdfContents e =
        write_edf_plus(f.edf, curve, breaths, {}, o, with_regions ? &regions : nullptr);
    std::string signals;
    for (const EdfRegionSignal& r : e.regions) signals += ", " + r.label;
    std::printf("wrote %s (EDF+: %lld s at %g Hz, %zu annotations%s%s)\n", f.edf.c_str(),
                e.records * static_cast<long long>(e.data_record_s), e.sample_rate_hz,
                e.annotations.size(), signals.empty() ? "" : "; Volume", signals.c_str());
  }
}

}  // namespace breathcam::app
