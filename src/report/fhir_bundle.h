#pragma once
/// The report as a FHIR R4 Bundle of Observations (docs/fhir.md): respiratory
/// rate, tidal volume, inspiratory and expiratory time, I:E and minute volume,
/// each with its code and UCUM unit, measured by a breathcam Device made of
/// the cameras used; a figure the analysis could not measure carries a
/// dataAbsentReason instead of a value. With ReportContext::regions also the
/// regional figures (issue 17): the thorax's and the patient's left side's
/// share of Vt and the thoraco-abdominal phase angle, in breathcam's own codes.
#include <string>

#include "breath/breath_analysis.h"
#include "report/report_json.h"

namespace breathcam {

struct FhirOptions {
  /// Observation.subject: a FHIR reference to the patient, "Patient/123" or
  /// an absolute URL. Empty (default): no subject, and the respiratory rate
  /// then claims no vital-signs profile (which requires one).
  std::string patient_reference;
  /// Wall-clock time of the curve's first sample, UTC, "YYYY-MM-DDThh:mm:ss[.ffffff]Z".
  /// Each Observation's effectivePeriod runs from it for ReportContext::duration_s.
  /// Empty (default): unknown (breathcam's sessions keep no wall-clock time);
  /// the Observations then have no effective time at all, since FHIR allows
  /// one to be left out but not made up, and the respiratory rate claims no
  /// vital-signs profile (which requires one).
  std::string start_utc;
  /// When the report was made, in the same form: Bundle.timestamp and each
  /// Observation.issued. Empty (default): neither is written, so that the same
  /// report gives the same bundle byte for byte.
  std::string issued_utc;
  /// Bundle.id, at most 64 of A–Z a–z 0–9 - and .; the entries' urn:uuid
  /// fullUrls derive from it. Empty (default): a name-based UUID of the
  /// report and these options, so the same report always gets the same id
  /// and a different one a different id.
  std::string bundle_id;
  /// Device.version of the breathcam Device. Empty (default): this build's
  /// version (the CMake project version).
  std::string software_version;
};

/// Throws Error naming the option when one is malformed: what
/// fhir_bundle_json checks first, for commands to check before long work.
void check_fhir_options(const FhirOptions& options);

/// The Bundle (type "collection") as JSON text. Throws Error naming the
/// option when an option is malformed, or when context.duration_s is
/// negative, not finite or over 10⁹ s while start_utc is given.
std::string fhir_bundle_json(const ReportContext& context, const BreathSummary& breaths,
                             const FhirOptions& options = {});
/// Writes it atomically (a temporary file renamed over `path`).
void write_fhir_bundle(const std::string& path, const ReportContext& context,
                       const BreathSummary& breaths, const FhirOptions& options = {});

}  // namespace breathcam
