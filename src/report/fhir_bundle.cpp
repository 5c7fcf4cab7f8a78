#include "report/fhir_bundle.h"

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/error.h"
#include "io/text_file.h"
#include "report/detail/name_uuid.h"
#include "report/detail/utc_time.h"

#ifndef BREATHCAM_VERSION
#error "BREATHCAM_VERSION must be defined (src/report/CMakeLists.txt)"
#endif

namespace breathcam {

namespace {

using Json = nlohmann::ordered_json;

constexpr const char* kWhere = "FHIR bundle";
constexpr const char* kLoinc = "http://loinc.org";
constexpr const char* kSnomed = "http://snomed.info/sct";
constexpr const char* kUcum = "http://unitsofmeasure.org";
constexpr const char* kCategory = "http://terminology.hl7.org/CodeSystem/observation-category";
constexpr const char* kAbsent = "http://terminology.hl7.org/CodeSystem/data-absent-reason";
constexpr const char* kRespRateProfile = "http://hl7.org/fhir/StructureDefinition/resprate";
/// breathcam's own codes, for the regional figures that no LOINC or SNOMED CT
/// code was found for (docs/fhir.md). A placeholder canonical URL (.example is
/// reserved, RFC 2606): a deployment that publishes a CodeSystem uses its own.
constexpr const char* kBreathcamCodes = "http://breathcam.example/fhir/CodeSystem/breathcam";

/// One figure of the report as an Observation; the codes' sources are in docs/fhir.md.
struct Figure {
  const char* key;  ///< names its fullUrl
  std::optional<double> value;
  const char* system;
  const char* code;
  const char* display;
  const char* ucum;
  const char* unit;
  int decimals;             ///< the value is written rounded to this many decimals
  bool vital_sign;          ///< category vital-signs (else exam) and, when complete, the profile
  std::string method = {};  ///< added to the shared method text
  std::vector<std::string> notes = {};  ///< after the shared notes
};

std::vector<Figure> figures(const BreathSummary& b) {
  return {
      {"respiratory-rate", b.rr_bpm, kLoinc, "9279-1", "Respiratory rate", "/min", "breaths/minute",
       1, true},
      {"tidal-volume", b.vt_ml, kSnomed, "13621006", "Tidal volume", "mL", "mL", 0, false},
      {"inspiratory-time", b.it_s, kLoinc, "60740-8", "Inspiration [Time] Respiratory system", "s",
       "s", 2, false},
      {"expiratory-time", b.te_s, kLoinc, "60739-0", "Expiration [Time] Respiratory system", "s",
       "s", 2, false},
      {"ie-ratio", b.ie_ratio, kLoinc, "75931-6", "Inspiration/Expiration time Ratio", "{ratio}",
       "ratio", 2, false},
      {"minute-volume", b.minute_volume_l_min, kLoinc, "20139-2", "Volume expired 1 minute",
       "L/min", "L/min", 2, false},
  };
}

// The regional figures (issue 17, docs/regions.md), with regions: the thorax's
// share and the phase angle always (absent when not measured), the left
// side's when the regional curves have sides (breathcam's own always do; a
// belt pair has none, and an Observation that says so would be noise).
std::vector<Figure> regional_figures(const ReportContext::Regions& g) {
  const RegionalSummary& a = g.analysis;
  const std::vector<std::string>& warnings = a.warnings;  // the regions' own, as in report.json
  bool sides = g.geometry || a.left_share_pct.has_value();
  for (const RegionalBreath& b : a.breaths) sides = sides || b.left_ml.has_value();
  std::vector<std::string> phase_notes = warnings;
  if (const int n = a.synchronous + a.asynchronous + a.paradoxical; n > 0)
    phase_notes.insert(phase_notes.begin(),
                       "breaths by phase relation: " + std::to_string(a.synchronous) +
                           " synchronous, " + std::to_string(a.asynchronous) + " asynchronous, " +
                           std::to_string(a.paradoxical) + " paradoxical (of " + std::to_string(n) +
                           " with an angle)");
  std::vector<Figure> f = {
      {"thorax-share", a.thorax_share_pct, kBreathcamCodes, "thorax-share-vt",
       "Thorax share of tidal volume", "%", "%", 1, false,
       "; the thorax's share of each breath's volume change, thorax / (thorax + abdomen), "
       "the mean over the breaths",
       warnings},
  };
  if (sides)
    f.push_back({"left-share", a.left_share_pct, kBreathcamCodes, "left-share-vt",
                 "Patient's left side share of tidal volume", "%", "%", 1, false,
                 "; the patient's left side's share of each breath's volume change, left / "
                 "(left + right), the mean over the breaths",
                 warnings});
  f.push_back({"taa-phase-angle", a.taa_deg, kBreathcamCodes, "taa-phase-angle",
               "Thoraco-abdominal phase angle", "deg", "degrees", 0, false,
               "; each breath's phase angle from the lag of the thorax and abdomen curves' "
               "cross-correlation, averaged on the circle, folded to 0-180 degrees",
               phase_notes});
  return f;
}

// FHIR strings are non-empty; JSON Schema validators (JavaScript's \S) also
// refuse Unicode spaces, which FHIR itself allows. Those and control
// characters become plain spaces, and the ends are trimmed.
std::string fhir_string(const std::string& s) {
  static const char* const kSpaces[] = {"\xC2\x85",     "\xC2\xA0",     "\xE1\x9A\x80",
                                        "\xE2\x80\xA8", "\xE2\x80\xA9", "\xE2\x80\xAF",
                                        "\xE2\x81\x9F", "\xE3\x80\x80", "\xEF\xBB\xBF"};
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    for (const char* sp : kSpaces)
      if (s.compare(i, std::char_traits<char>::length(sp), sp) == 0)
        n = std::char_traits<char>::length(sp);
    if (n == 0 && c == 0xE2 && i + 2 < s.size() && static_cast<unsigned char>(s[i + 1]) == 0x80 &&
        static_cast<unsigned char>(s[i + 2]) <= 0x8A)
      n = 3;  // U+2000–U+200A
    if (n > 0 || c < 0x20 || c == 0x7F) {
      out += ' ';
      i += n > 0 ? n : 1;
    } else {
      out += s[i++];
    }
  }
  const auto first = out.find_first_not_of(' ');
  if (first == std::string::npos) return "";
  return out.substr(first, out.find_last_not_of(' ') - first + 1);
}

Json coding(const char* system, const char* code, const char* display) {
  return Json{{"system", system}, {"code", code}, {"display", display}};
}

Json concept(const char* system, const char* code, const char* display) {
  return Json{{"coding", Json::array({coding(system, code, display)})}, {"text", display}};
}

std::int64_t utc_option(const std::string& text, const char* name) {
  const auto us = detail::parse_utc_us(text);
  if (!us)
    fail(kWhere, std::string(name) + " \"" + text +
                     "\" is not a UTC time YYYY-MM-DDThh:mm:ss[.ffffff]Z (a real date, from 1970)");
  return *us;
}

/// The figures' shared context: Observation.effectivePeriod, issued, notes.
struct Shared {
  std::optional<Json> period;
  std::string issued;
  std::string subject;
  Json device_ref;
  Json notes = Json::array();
  std::string method;
};

Json observation(const Figure& f, const std::string& uuid, const Shared& s) {
  Json o;
  o["resourceType"] = "Observation";
  o["id"] = uuid;
  // The profile requires a patient and an effective time (hl7.org/fhir/R4/vitalsigns.html).
  if (f.vital_sign && s.period && !s.subject.empty())
    o["meta"] = {{"profile", Json::array({kRespRateProfile})}};
  o["status"] = "final";
  o["category"] = Json::array({f.vital_sign ? concept(kCategory, "vital-signs", "Vital Signs")
                                            : concept(kCategory, "exam", "Exam")});
  o["code"] = concept(f.system, f.code, f.display);
  if (!s.subject.empty()) o["subject"] = {{"reference", s.subject}};
  if (s.period) o["effectivePeriod"] = *s.period;
  if (!s.issued.empty()) o["issued"] = s.issued;
  if (f.value && std::isfinite(*f.value)) {
    const double scale = std::pow(10.0, f.decimals);
    o["valueQuantity"] = {{"value", std::round(*f.value * scale) / scale},
                          {"unit", f.unit},
                          {"system", kUcum},
                          {"code", f.ucum}};
  } else {
    Json reason = concept(kAbsent, "unknown", "Unknown");
    reason["text"] = f.value ? "not a finite number" : "not measurable from this recording";
    o["dataAbsentReason"] = reason;
  }
  Json notes = s.notes;
  for (const std::string& n : f.notes)
    if (const std::string text = fhir_string(n); !text.empty()) notes.push_back({{"text", text}});
  if (!notes.empty()) o["note"] = std::move(notes);
  o["method"] = {{"text", s.method + f.method}};
  o["device"] = s.device_ref;
  return o;
}

Json device(const std::string& uuid, const std::string& name, const char* name_type,
            const std::string& version, const std::optional<std::string>& parent_url) {
  Json d;
  d["resourceType"] = "Device";
  d["id"] = uuid;
  d["deviceName"] = Json::array({{{"name", name}, {"type", name_type}}});
  if (!version.empty()) d["version"] = Json::array({{{"value", version}}});
  if (parent_url) d["parent"] = {{"reference", *parent_url}};
  return d;
}

}  // namespace

void check_fhir_options(const FhirOptions& o) {
  if (!o.start_utc.empty()) utc_option(o.start_utc, "start time");
  if (!o.issued_utc.empty()) utc_option(o.issued_utc, "issue time");
  for (const char c : o.patient_reference)
    if (static_cast<unsigned char>(c) <= 0x20 || c == 0x7F)
      fail(kWhere, "patient reference \"" + o.patient_reference +
                       "\" has a space or control character (expected e.g. Patient/123)");
  bool id_ok = o.bundle_id.size() <= 64;
  for (const char c : o.bundle_id)
    id_ok = id_ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.');
  if (!id_ok) fail(kWhere, "bundle id \"" + o.bundle_id + "\" is not 1–64 of A–Z a–z 0–9 - .");
}

std::string fhir_bundle_json(const ReportContext& c, const BreathSummary& b,
                             const FhirOptions& options) {
  check_fhir_options(options);
  std::string version = fhir_string(options.software_version);
  if (version.empty()) version = BREATHCAM_VERSION;

  // Identifiers: the same report and options always give the same UUIDs.
  const std::string seed = options.bundle_id.empty()
                               ? report_json(c, b) + "\n" + options.patient_reference + "\n" +
                                     options.start_utc + "\n" + options.issued_utc + "\n" + version
                               : options.bundle_id;
  const std::string bundle_uuid =
      detail::name_uuid(detail::kUrlNamespaceUuid, "urn:breathcam:fhir-bundle:" + seed);
  const auto uuid_of = [&](const std::string& key) { return detail::name_uuid(bundle_uuid, key); };

  Shared s;
  s.subject = options.patient_reference;
  if (!options.start_utc.empty()) {
    if (!(c.duration_s >= 0 && c.duration_s <= 1e9))  // NaN too; 1e9 s is 31 years
      fail(kWhere, "the recording's duration (" + std::to_string(c.duration_s) +
                       " s) is negative, not finite or implausibly long");
    const std::int64_t start = utc_option(options.start_utc, "start time");
    s.period = Json{{"start", options.start_utc},
                    {"end", detail::format_utc_us(start + static_cast<std::int64_t>(
                                                              std::llround(c.duration_s * 1e6)))}};
  }
  if (!options.issued_utc.empty()) s.issued = options.issued_utc;
  char quality[96];
  std::snprintf(quality, sizeof quality,
                "breathcam quality %.2f (0-1: how clearly the curve shows breathing)", b.quality);
  s.notes.push_back({{"text", quality}});
  std::vector<std::string> warnings = c.warnings;
  warnings.insert(warnings.end(), b.warnings.begin(), b.warnings.end());
  for (const std::string& w : warnings)
    if (const std::string text = fhir_string(w); !text.empty()) s.notes.push_back({{"text", text}});
  s.method = "Breaths on the torso's volume-time curve from depth cameras (breathcam, method " +
             (c.method.empty() ? std::string("unknown") : fhir_string(c.method)) + ")";
  if (b.rr_source == "spectrum") s.method += "; respiratory rate from the curve's spectrum";

  Json entries = Json::array();
  const auto add = [&](const std::string& uuid, Json resource) {
    entries.push_back({{"fullUrl", "urn:uuid:" + uuid}, {"resource", std::move(resource)}});
  };
  const std::string system_uuid = uuid_of("Device/breathcam");
  add(system_uuid, device(system_uuid, "breathcam", "manufacturer-name", version, std::nullopt));
  for (std::size_t i = 0; i < c.cameras_used.size(); ++i) {
    std::string name = fhir_string(c.cameras_used[i]);
    if (name.empty()) name = "camera " + std::to_string(i + 1);
    const std::string uuid = uuid_of("Device/camera/" + std::to_string(i));
    add(uuid, device(uuid, name, "user-friendly-name", "", "urn:uuid:" + system_uuid));
  }
  s.device_ref = {{"reference", "urn:uuid:" + system_uuid}, {"display", "breathcam " + version}};
  std::vector<Figure> all = figures(b);
  if (c.regions) {
    const std::vector<Figure> regional = regional_figures(*c.regions);
    all.insert(all.end(), regional.begin(), regional.end());
  }
  for (const Figure& f : all) {
    const std::string uuid = uuid_of(std::string("Observation/") + f.key);
    add(uuid, observation(f, uuid, s));
  }

  Json bundle;
  bundle["resourceType"] = "Bundle";
  bundle["id"] = options.bundle_id.empty() ? bundle_uuid : options.bundle_id;
  bundle["identifier"] = {{"system", "urn:ietf:rfc:3986"}, {"value", "urn:uuid:" + bundle_uuid}};
  bundle["type"] = "collection";
  if (!options.issued_utc.empty()) bundle["timestamp"] = options.issued_utc;
  bundle["entry"] = std::move(entries);
  return bundle.dump(1, ' ', false, Json::error_handler_t::replace) + "\n";
}

void write_fhir_bundle(const std::string& path, const ReportContext& c, const BreathSummary& b,
                       const FhirOptions& options) {
  write_text_file(path, fhir_bundle_json(c, b, options));
}

}  // namespace breathcam
