// Writes FHIR bundles for the schema test (tests/fhir/validate.mjs):
// OUTDIR/valid/*.json, as fhir_bundle_json makes them (every figure measured,
// every figure null, no time nor patient, …), and OUTDIR/invalid/*.json, each
// the first of them broken in one way the FHIR R4 schema must reject.
// Usage: fhir_bundle_examples OUTDIR
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/error.h"
#include "io/text_file.h"
#include "report/fhir_bundle.h"

namespace fs = std::filesystem;
using breathcam::BreathSummary;
using breathcam::FhirOptions;
using breathcam::ReportContext;
using nlohmann::ordered_json;

namespace {

BreathSummary measured() {
  BreathSummary b;
  b.rr_bpm = 15.04;
  b.rr_sd_bpm = 0.4;
  b.vt_ml = 498.6;
  b.it_s = 1.514;
  b.te_s = 2.486;
  b.ie_ratio = 1.514 / 2.486;
  b.minute_volume_l_min = 7.4989;
  b.rr_source = "breaths";
  b.quality = 0.934;
  return b;
}

// The first Observation of a bundle (the respiratory rate).
ordered_json& first_observation(ordered_json& bundle) {
  for (auto& e : bundle["entry"])
    if (e["resource"]["resourceType"] == "Observation") return e["resource"];
  throw breathcam::Error("no Observation in the bundle");
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fhir_bundle_examples OUTDIR\n");
    return 2;
  }
  const fs::path out(argv[1]);
  fs::remove_all(out / "valid");  // no stale example from an earlier run
  fs::remove_all(out / "invalid");
  fs::create_directories(out / "valid");
  fs::create_directories(out / "invalid");

  const ReportContext two_cameras{"sessions/exp01",         "heightfield", {"cam0", "cam1"}, 60, 30,
                                  {"cam1 dropped 3 frames"}};
  FhirOptions full;
  full.patient_reference = "Patient/example";
  full.start_utc = "2024-02-29T23:59:30Z";
  full.issued_utc = "2024-03-01T08:00:00.250Z";
  const std::string measured_json = breathcam::fhir_bundle_json(two_cameras, measured(), full);
  breathcam::write_text_file((out / "valid" / "measured.json").string(), measured_json);

  BreathSummary none;
  none.warnings = {"no breath found: the curve is flat"};
  breathcam::write_fhir_bundle((out / "valid" / "all-null.json").string(), two_cameras, none, full);
  breathcam::write_fhir_bundle((out / "valid" / "all-null-no-time-no-patient.json").string(),
                               two_cameras, none);

  BreathSummary spectrum = measured();
  spectrum.rr_source = "spectrum";
  spectrum.vt_ml.reset();
  spectrum.minute_volume_l_min.reset();
  const ReportContext one_camera{"curve.csv",
                                 "curve",
                                 {"cam\xC2\xA0"
                                  "0"},
                                 12.345,
                                 15,
                                 {""}};
  FhirOptions fractional;
  fractional.start_utc = "2025-12-31T23:59:59.999999Z";
  fractional.bundle_id = "exp01.run-2";
  breathcam::write_fhir_bundle((out / "valid" / "spectrum-one-camera.json").string(), one_camera,
                               spectrum, fractional);
  const ReportContext no_cameras{"", "", {}, 0, 0, {}};
  breathcam::write_fhir_bundle((out / "valid" / "no-cameras.json").string(), no_cameras,
                               measured());

  // Near misses of a real bundle, each of which the schema must refuse. (Not
  // among them: a string where an object belongs, e.g. "dataAbsentReason":
  // "unknown". The R4 schema gives its complex types no "type": "object", so
  // it lets that through; docs/fhir.md.)
  const std::vector<std::pair<std::string, std::function<void(ordered_json&)>>> broken = {
      {"status-not-a-code", [](ordered_json& b) { first_observation(b)["status"] = "done"; }},
      {"value-a-string",
       [](ordered_json& b) { first_observation(b)["valueQuantity"]["value"] = "15.0"; }},
      {"misspelt-element",
       [](ordered_json& b) {
         ordered_json& o = first_observation(b);
         o["valueQuantit"] = o["valueQuantity"];
         o.erase("valueQuantity");
       }},
      {"end-not-a-datetime",
       [](ordered_json& b) {
         first_observation(b)["effectivePeriod"]["end"] = "2024-03-01 00:00:15Z";
       }},
      {"no-code", [](ordered_json& b) { first_observation(b).erase("code"); }},
      {"id-not-an-id", [](ordered_json& b) { first_observation(b)["id"] = "obs/1"; }},
      {"device-name-type-not-a-code",
       [](ordered_json& b) { b["entry"][0]["resource"]["deviceName"][0]["type"] = "nickname"; }},
      {"bundle-type-not-a-code", [](ordered_json& b) { b["type"] = "report"; }},
  };
  for (const auto& [name, breaking] : broken) {
    ordered_json bundle = ordered_json::parse(measured_json);
    breaking(bundle);
    breathcam::write_text_file((out / "invalid" / (name + ".json")).string(),
                               bundle.dump(1) + "\n");
  }
  std::printf("wrote %s/valid and %s/invalid\n", out.string().c_str(), out.string().c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "fhir_bundle_examples: %s\n", e.what());
  return 1;
}
