#include "report/fhir_bundle.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "io/error.h"
#include "report/detail/name_uuid.h"
#include "report/detail/utc_time.h"

namespace breathcam {
namespace {

using nlohmann::json;

ReportContext context() {
  return {"sessions/exp01", "heightfield", {"cam0", "cam1"}, 60, 30, {"cam1 dropped 3 frames"}};
}

BreathSummary measured() {
  BreathSummary b;
  b.rr_bpm = 15.04;
  b.vt_ml = 498.6;
  b.it_s = 1.514;
  b.te_s = 2.486;
  b.ie_ratio = 1.514 / 2.486;  // 0.609…
  b.minute_volume_l_min = 7.4989;
  b.rr_source = "breaths";
  b.quality = 0.934;
  return b;
}

// Entries by resource type, and each Observation by its first code.
struct Parsed {
  json bundle;
  std::vector<json> devices;
  std::map<std::string, json> obs;
};

Parsed parse(const std::string& text) {
  Parsed p{json::parse(text), {}, {}};
  for (const json& e : p.bundle["entry"]) {
    const json& r = e["resource"];
    if (r["resourceType"] == "Device") p.devices.push_back(r);
    if (r["resourceType"] == "Observation") p.obs[r["code"]["coding"][0]["code"]] = r;
  }
  return p;
}

TEST(FhirBundle, CodesUnitsAndValues) {
  const Parsed p = parse(fhir_bundle_json(context(), measured()));
  EXPECT_EQ(p.bundle["resourceType"], "Bundle");
  EXPECT_EQ(p.bundle["type"], "collection");
  ASSERT_EQ(p.obs.size(), 6u);
  // code → {system, display, UCUM code, value as written}
  const std::map<std::string, std::tuple<std::string, std::string, std::string, double>> want = {
      {"9279-1", {"http://loinc.org", "Respiratory rate", "/min", 15.0}},
      {"13621006", {"http://snomed.info/sct", "Tidal volume", "mL", 499}},
      {"60740-8", {"http://loinc.org", "Inspiration [Time] Respiratory system", "s", 1.51}},
      {"60739-0", {"http://loinc.org", "Expiration [Time] Respiratory system", "s", 2.49}},
      {"75931-6", {"http://loinc.org", "Inspiration/Expiration time Ratio", "{ratio}", 0.61}},
      {"20139-2", {"http://loinc.org", "Volume expired 1 minute", "L/min", 7.5}}};
  for (const auto& [code, w] : want) {
    SCOPED_TRACE(code);
    ASSERT_EQ(p.obs.count(code), 1u);
    const json& o = p.obs.at(code);
    EXPECT_EQ(o["status"], "final");
    EXPECT_EQ(o["code"]["coding"][0]["system"], std::get<0>(w));
    EXPECT_EQ(o["code"]["coding"][0]["display"], std::get<1>(w));
    EXPECT_EQ(o["code"]["text"], std::get<1>(w));
    const json& q = o["valueQuantity"];
    EXPECT_EQ(q["system"], "http://unitsofmeasure.org");
    EXPECT_EQ(q["code"], std::get<2>(w));
    EXPECT_FALSE(q["unit"].get<std::string>().empty());
    EXPECT_DOUBLE_EQ(q["value"].get<double>(), std::get<3>(w));
    EXPECT_FALSE(o.contains("dataAbsentReason"));  // obs-6: a value or a reason, not both
    EXPECT_EQ(o["category"][0]["coding"][0]["system"],
              "http://terminology.hl7.org/CodeSystem/observation-category");
    EXPECT_EQ(o["category"][0]["coding"][0]["code"], code == "9279-1" ? "vital-signs" : "exam");
    EXPECT_NE(o["note"][0]["text"].get<std::string>().find("quality 0.93"), std::string::npos);
    EXPECT_EQ(o["note"][1]["text"], "cam1 dropped 3 frames");
  }
}

TEST(FhirBundle, NullFiguresGetADataAbsentReasonAndNoValue) {
  BreathSummary none;  // nothing measurable
  none.warnings = {"no breath found: the curve is flat"};
  const Parsed p = parse(fhir_bundle_json(context(), none));
  ASSERT_EQ(p.obs.size(), 6u);
  for (const auto& [code, o] : p.obs) {
    SCOPED_TRACE(code);
    EXPECT_FALSE(o.contains("valueQuantity"));
    const json& r = o["dataAbsentReason"];
    EXPECT_EQ(r["coding"][0]["system"], "http://terminology.hl7.org/CodeSystem/data-absent-reason");
    EXPECT_EQ(r["coding"][0]["code"], "unknown");
    // The warnings, the volume stage's first, say why.
    ASSERT_EQ(o["note"].size(), 3u);
    EXPECT_EQ(o["note"][1]["text"], "cam1 dropped 3 frames");
    EXPECT_EQ(o["note"][2]["text"], "no breath found: the curve is flat");
  }
  BreathSummary half = measured();  // only some missing
  half.vt_ml.reset();
  half.minute_volume_l_min = std::nan("");
  const Parsed q = parse(fhir_bundle_json(context(), half));
  EXPECT_TRUE(q.obs.at("13621006").contains("dataAbsentReason"));
  EXPECT_TRUE(q.obs.at("20139-2").contains("dataAbsentReason"));  // NaN is no number
  EXPECT_TRUE(q.obs.at("9279-1").contains("valueQuantity"));
}

constexpr const char* kBreathcamCodes = "http://breathcam.example/fhir/CodeSystem/breathcam";

// A processed session's regions (breathcam's own grid split: with sides).
ReportContext with_regions() {
  ReportContext c = context();
  ReportContext::Regions g;
  g.geometry = true;
  g.analysis.thorax_share_pct = 38.46;
  g.analysis.thorax_share_sd_pct = 4.2;
  g.analysis.left_share_pct = 51.23;
  g.analysis.taa_deg = 23.6;
  g.analysis.synchronous = 10;
  g.analysis.asynchronous = 3;
  g.analysis.paradoxical = 1;
  g.analysis.warnings = {"regions: thorax share varies"};
  c.regions = g;
  return c;
}

TEST(FhirBundle, RegionalFiguresAreObservationsInBreathcamCodes) {
  const Parsed p = parse(fhir_bundle_json(with_regions(), measured()));
  ASSERT_EQ(p.obs.size(), 9u);
  // code → {display, UCUM code, unit, value as written}
  const std::map<std::string, std::tuple<std::string, std::string, std::string, double>> want = {
      {"thorax-share-vt", {"Thorax share of tidal volume", "%", "%", 38.5}},
      {"left-share-vt", {"Patient's left side share of tidal volume", "%", "%", 51.2}},
      {"taa-phase-angle", {"Thoraco-abdominal phase angle", "deg", "degrees", 24}}};
  for (const auto& [code, w] : want) {
    SCOPED_TRACE(code);
    ASSERT_EQ(p.obs.count(code), 1u);
    const json& o = p.obs.at(code);
    EXPECT_EQ(o["status"], "final");
    EXPECT_EQ(o["code"]["coding"][0]["system"], kBreathcamCodes);
    EXPECT_EQ(o["code"]["coding"][0]["display"], std::get<0>(w));
    EXPECT_EQ(o["code"]["text"], std::get<0>(w));
    const json& q = o["valueQuantity"];
    EXPECT_EQ(q["system"], "http://unitsofmeasure.org");
    EXPECT_EQ(q["code"], std::get<1>(w));
    EXPECT_EQ(q["unit"], std::get<2>(w));
    EXPECT_DOUBLE_EQ(q["value"].get<double>(), std::get<3>(w));
    EXPECT_FALSE(o.contains("dataAbsentReason"));
    EXPECT_EQ(o["category"][0]["coding"][0]["code"], "exam");
    EXPECT_FALSE(o.contains("meta"));
    EXPECT_EQ(o["device"]["reference"], p.bundle["entry"][0]["fullUrl"]);
    // The shared notes, then the regions' own warning.
    const json& notes = o["note"];
    EXPECT_NE(notes[0]["text"].get<std::string>().find("quality 0.93"), std::string::npos);
    EXPECT_EQ(notes[1]["text"], "cam1 dropped 3 frames");
    EXPECT_EQ(notes[2]["text"], code == "taa-phase-angle"
                                    ? "breaths by phase relation: 10 synchronous, 3 "
                                      "asynchronous, 1 paradoxical (of 14 with an angle)"
                                    : "regions: thorax share varies");
    EXPECT_EQ(notes.back()["text"], "regions: thorax share varies");
    EXPECT_EQ(notes.size(), code == "taa-phase-angle" ? 4u : 3u);
    EXPECT_EQ(o["method"]["text"].get<std::string>().rfind(
                  "Breaths on the torso's volume-time curve from depth cameras (breathcam, "
                  "method heightfield); ",
                  0),
              0u);
  }
  EXPECT_NE(
      p.obs.at("taa-phase-angle")["method"]["text"].get<std::string>().find("cross-correlation"),
      std::string::npos);
  // The breath figures keep their notes: the regions' warnings are the regional Observations'.
  EXPECT_EQ(p.obs.at("9279-1")["note"].size(), 2u);
  // After the six breath figures, in this order.
  std::vector<std::string> order;
  for (const json& e : p.bundle["entry"])
    if (e["resource"]["resourceType"] == "Observation")
      order.push_back(e["resource"]["code"]["coding"][0]["code"]);
  ASSERT_EQ(order.size(), 9u);
  EXPECT_EQ(order[6], "thorax-share-vt");
  EXPECT_EQ(order[7], "left-share-vt");
  EXPECT_EQ(order[8], "taa-phase-angle");
  // The regions are part of the report the bundle's id derives from.
  EXPECT_NE(p.bundle["id"], parse(fhir_bundle_json(context(), measured())).bundle["id"]);
  EXPECT_EQ(fhir_bundle_json(with_regions(), measured()),
            fhir_bundle_json(with_regions(), measured()));
}

TEST(FhirBundle, RegionalFiguresOnlyWithRegions) {
  // No regions: the six breath figures, nothing in breathcam's codes.
  const Parsed none = parse(fhir_bundle_json(context(), measured()));
  ASSERT_EQ(none.obs.size(), 6u);
  for (const auto& [code, o] : none.obs)
    EXPECT_NE(o["code"]["coding"][0]["system"], kBreathcamCodes) << code;

  // Regions, nothing measured (no breath): a dataAbsentReason for each, and
  // breathcam's own split still has sides.
  ReportContext c = with_regions();
  c.regions->analysis = {};
  const Parsed empty = parse(fhir_bundle_json(c, measured()));
  ASSERT_EQ(empty.obs.size(), 9u);
  for (const char* code : {"thorax-share-vt", "left-share-vt", "taa-phase-angle"}) {
    SCOPED_TRACE(code);
    const json& o = empty.obs.at(code);
    EXPECT_FALSE(o.contains("valueQuantity"));
    EXPECT_EQ(o["dataAbsentReason"]["coding"][0]["code"], "unknown");
    EXPECT_EQ(o["note"].size(), 2u);  // no phase relation counted, no regional warning
  }
  c.regions->analysis.taa_deg = std::nan("");
  EXPECT_TRUE(parse(fhir_bundle_json(c, measured()))
                  .obs.at("taa-phase-angle")
                  .contains("dataAbsentReason"));

  // Curves brought in without sides (a belt pair: analyse, no geometry): no
  // left share at all; with sides (a breath's left_ml), one.
  c = with_regions();
  c.regions->geometry = false;
  c.regions->analysis.left_share_pct.reset();
  c.regions->analysis.breaths.resize(2);
  const Parsed belt = parse(fhir_bundle_json(c, measured()));
  EXPECT_EQ(belt.obs.size(), 8u);
  EXPECT_EQ(belt.obs.count("left-share-vt"), 0u);
  EXPECT_EQ(belt.obs.count("thorax-share-vt"), 1u);
  c.regions->analysis.breaths[1].left_ml = 120;
  c.regions->analysis.breaths[1].right_ml = 110;
  const Parsed sides = parse(fhir_bundle_json(c, measured()));
  ASSERT_EQ(sides.obs.count("left-share-vt"), 1u);
  EXPECT_TRUE(sides.obs.at("left-share-vt").contains("dataAbsentReason"));
}

TEST(FhirBundle, DevicesAreBreathcamAndItsCameras) {
  const Parsed p = parse(fhir_bundle_json(context(), measured()));
  ASSERT_EQ(p.devices.size(), 3u);
  const json& system = p.devices[0];
  EXPECT_EQ(system["deviceName"][0]["name"], "breathcam");
  EXPECT_FALSE(system["version"][0]["value"].get<std::string>().empty());
  const std::string system_url = p.bundle["entry"][0]["fullUrl"];
  EXPECT_EQ(system_url, "urn:uuid:" + system["id"].get<std::string>());
  EXPECT_EQ(p.devices[1]["deviceName"][0]["name"], "cam0");
  EXPECT_EQ(p.devices[2]["deviceName"][0]["name"], "cam1");
  for (int i : {1, 2}) EXPECT_EQ(p.devices[i]["parent"]["reference"], system_url);
  for (const auto& [code, o] : p.obs) EXPECT_EQ(o["device"]["reference"], system_url) << code;
  // bdl-7: fullUrls are unique; each resource's id is its UUID.
  std::set<std::string> urls;
  for (const json& e : p.bundle["entry"]) {
    urls.insert(e["fullUrl"].get<std::string>());
    EXPECT_EQ(e["fullUrl"], "urn:uuid:" + e["resource"]["id"].get<std::string>());
  }
  EXPECT_EQ(urls.size(), p.bundle["entry"].size());
}

TEST(FhirBundle, EffectivePeriodSubjectAndProfile) {
  ReportContext c = context();
  c.duration_s = 45.5;
  FhirOptions o;
  o.patient_reference = "Patient/p-17";
  o.start_utc = "2024-02-29T23:59:30Z";
  o.issued_utc = "2024-03-01T08:00:00Z";
  const Parsed p = parse(fhir_bundle_json(c, measured(), o));
  EXPECT_EQ(p.bundle["timestamp"], "2024-03-01T08:00:00Z");
  for (const auto& [code, ob] : p.obs) {
    SCOPED_TRACE(code);
    EXPECT_EQ(ob["subject"]["reference"], "Patient/p-17");
    EXPECT_EQ(ob["effectivePeriod"]["start"], "2024-02-29T23:59:30Z");
    EXPECT_EQ(ob["effectivePeriod"]["end"], "2024-03-01T00:00:15.500Z");
    EXPECT_EQ(ob["issued"], "2024-03-01T08:00:00Z");
    EXPECT_EQ(ob.contains("meta"), code == "9279-1");
  }
  EXPECT_EQ(p.obs.at("9279-1")["meta"]["profile"][0],
            "http://hl7.org/fhir/StructureDefinition/resprate");

  // Without a start time no effective time is made up, and no profile claimed.
  o.start_utc.clear();
  const Parsed q = parse(fhir_bundle_json(c, measured(), o));
  for (const auto& [code, ob] : q.obs) {
    EXPECT_FALSE(ob.contains("effectivePeriod")) << code;
    EXPECT_FALSE(ob.contains("effectiveDateTime")) << code;
    EXPECT_FALSE(ob.contains("meta")) << code;
  }
}

TEST(FhirBundle, IdsAreDeterministic) {
  const std::string a = fhir_bundle_json(context(), measured());
  EXPECT_EQ(a, fhir_bundle_json(context(), measured()));  // byte for byte
  BreathSummary other = measured();
  other.vt_ml = 450;
  EXPECT_NE(json::parse(a)["id"], json::parse(fhir_bundle_json(context(), other))["id"]);
  FhirOptions o;
  o.bundle_id = "exp01.run-2";
  const json named = json::parse(fhir_bundle_json(context(), measured(), o));
  EXPECT_EQ(named["id"], "exp01.run-2");
  // The entries' UUIDs derive from the given id alone.
  EXPECT_EQ(named["entry"][0]["fullUrl"],
            json::parse(fhir_bundle_json(context(), other, o))["entry"][0]["fullUrl"]);
}

TEST(FhirBundle, MalformedOptionsThrowErrorsNamingThem) {
  const auto message = [](const FhirOptions& o) {
    try {
      fhir_bundle_json(context(), measured(), o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  FhirOptions o;
  for (const char* bad : {"2024-02-30T00:00:00Z", "2024-01-01 00:00:00Z", "2024-01-01T00:00:00",
                          "2024-01-01T00:00:00+01:00", "2024-01-01T00:00Z", "1969-12-31T23:59:59Z",
                          "2024-01-01T00:00:00.1234567Z"}) {
    o.start_utc = bad;
    EXPECT_NE(message(o).find("start time \"" + std::string(bad) + "\""), std::string::npos) << bad;
  }
  o = {};
  o.issued_utc = "yesterday";
  EXPECT_NE(message(o).find("issue time"), std::string::npos);
  o = {};
  o.bundle_id = "exp/01";
  EXPECT_NE(message(o).find("bundle id"), std::string::npos);
  o = {};
  o.patient_reference = "Patient 1";
  EXPECT_NE(message(o).find("patient reference"), std::string::npos);
  o = {};
  o.start_utc = "2024-01-01T00:00:00Z";
  ReportContext c = context();
  c.duration_s = -1;
  EXPECT_THROW(fhir_bundle_json(c, measured(), o), Error);
}

TEST(FhirBundle, StringsFhirAccepts) {
  ReportContext c = context();
  c.cameras_used = {"",
                    "cam\xC2\xA0"
                    "1"};  // empty; a no-break space
  c.warnings = {"", "  tab\there  "};
  const Parsed p = parse(fhir_bundle_json(c, measured()));
  EXPECT_EQ(p.devices[1]["deviceName"][0]["name"], "camera 1");
  EXPECT_EQ(p.devices[2]["deviceName"][0]["name"], "cam 1");
  const json& notes = p.obs.at("9279-1")["note"];
  ASSERT_EQ(notes.size(), 2u);  // quality, and the one warning with text
  EXPECT_EQ(notes[1]["text"], "tab here");
}

TEST(FhirBundle, WritesTheFileAtomically) {
  const char* tmp = std::getenv("BREATHCAM_TEST_TMP");
  const std::filesystem::path dir =
      std::filesystem::path(tmp ? tmp : std::filesystem::temp_directory_path().string()) / "fhir";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "bundle.json").string();
  write_fhir_bundle(path, context(), measured());
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), fhir_bundle_json(context(), measured()));
  EXPECT_THROW(write_fhir_bundle((dir / "no-such-dir" / "b.json").string(), context(), measured()),
               Error);
}

TEST(NameUuid, MatchesRfc4122Version5) {
  // Python's uuid.uuid5(uuid.NAMESPACE_DNS, "www.example.com").
  EXPECT_EQ(detail::name_uuid("6ba7b810-9dad-11d1-80b4-00c04fd430c8", "www.example.com"),
            "2ed6657d-e927-568b-95e1-2665a8aea6a2");
  EXPECT_EQ(detail::name_uuid(detail::kUrlNamespaceUuid, "x"),
            "4cd605e7-afa2-5360-b5b9-c5e9fb5c76f4");
  EXPECT_EQ(detail::sha1_hex("abc"), "a9993e364706816aba3e25717850c26c9cd0d89d");  // FIPS 180
  EXPECT_EQ(detail::sha1_hex(std::string(1000, 'a')).size(), 40u);
  EXPECT_THROW(detail::name_uuid("not-a-uuid", "x"), Error);
}

TEST(UtcTime, ParsesAndFormatsFhirInstants) {
  EXPECT_EQ(detail::parse_utc_us("1970-01-01T00:00:00Z"), 0);
  EXPECT_EQ(detail::parse_utc_us("1970-01-02T00:00:01.5Z"), 86401500000);
  EXPECT_EQ(detail::format_utc_us(0), "1970-01-01T00:00:00Z");
  EXPECT_EQ(detail::format_utc_us(86401500000), "1970-01-02T00:00:01.500Z");
  EXPECT_EQ(detail::format_utc_us(1), "1970-01-01T00:00:00.000001Z");
  for (const char* t : {"2000-02-29T12:34:56Z", "2024-12-31T23:59:59.999999Z"})
    EXPECT_EQ(detail::format_utc_us(*detail::parse_utc_us(t)), t);
  EXPECT_FALSE(detail::parse_utc_us("1900-02-29T00:00:00Z"));
  EXPECT_FALSE(detail::parse_utc_us("2023-02-29T00:00:00Z"));
  EXPECT_FALSE(detail::parse_utc_us("2024-01-01T24:00:00Z"));
  EXPECT_FALSE(detail::parse_utc_us("2024-01-01T00:00:60Z"));
  EXPECT_FALSE(detail::parse_utc_us("2024-01-01T00:00:00.Z"));
  EXPECT_FALSE(detail::parse_utc_us("2024-01-01T00:00:00Zjunk"));
}

}  // namespace
}  // namespace breathcam
