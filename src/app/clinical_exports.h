#pragma once
// The report in clinical formats beside report.json, for `process` and
// `analyse`: --fhir FILE (a FHIR R4 Bundle, docs/fhir.md) and --edf FILE
// (the curve, its regional curves and its breaths as EDF+, docs/exports.md).
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "breath/breath_analysis.h"
#include "breath/regional_breaths.h"
#include "report/report_json.h"

namespace breathcam::app {

struct ExportFlags {
  std::string fhir;          ///< --fhir FILE; empty: none
  std::string fhir_patient;  ///< --fhir-patient REF (Observation.subject)
  std::string edf;           ///< --edf FILE; empty: none
  std::string start_utc;     ///< --start-utc TIME: the curve's first sample, both exports
};

void add_export_flags(CLI::App* cmd, ExportFlags& flags);
/// Throws Error on a malformed flag: called before the long work.
void check_export_flags(const ExportFlags& flags);
/// A session's label as EDF+'s recording field holds it: the folder's name,
/// printable ASCII ('_' for anything else), at most 30 characters.
std::string edf_recording_name(const std::string& label);
/// Writes every file the flags ask for; prints what it wrote. regions: the
/// curve's regional curves when context.regions is set (the EDF+ file's
/// Thorax, Abdomen, Left, Right signals; the FHIR bundle takes its regional
/// figures from context.regions); empty (the default): none.
void write_exports(const ExportFlags& flags, const ReportContext& context,
                   const std::vector<VolumeSample>& curve, const BreathSummary& breaths,
                   const RegionalCurves& regions = {});

}  // namespace breathcam::app
