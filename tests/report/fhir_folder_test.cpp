#include "report/fhir_folder.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "io/error.h"
#include "report/detail/utc_time.h"
#include "test_util.h"

namespace breathcam {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

ReportContext context() {
  return {"sim:apnea", "heightfield", {"cam0", "cam1"}, 60, 15, {}};
}

BreathSummary measured() {
  BreathSummary b;
  b.rr_bpm = 40.2;
  b.quality = 0.9;
  return b;
}

// A restarted monitor numbers on from the highest bundle already there, and
// other files (another bed's, a name with letters for digits) do not count.
TEST(FhirFolder, NumbersOnFromWhatIsThere) {
  test::TempDir tmp;
  const fs::path dir = tmp / "fhir";
  fs::create_directories(dir);
  for (const char* name :
       {"icu-3-000007.json", "icu-3-00x9.json", "icu-4-000050.json", "icu-3-000002.json"})
    std::ofstream(dir / name) << "{}";
  FhirFolder folder(dir.string(), "icu-3");
  EXPECT_EQ(folder.next(), 8);
  const std::string first = folder.write(context(), measured(), {}, false);
  EXPECT_EQ(fs::path(first).filename(), "icu-3-000008.json");
  EXPECT_EQ(fs::path(folder.write(context(), measured(), {}, false)).filename(),
            "icu-3-000009.json");
  // Not live: no effective time (the recording's wall-clock time is unknown), but issued now.
  const json b = json::parse(std::ifstream(first));
  ASSERT_TRUE(b.contains("timestamp"));
  for (const json& e : b["entry"])
    EXPECT_FALSE(e["resource"].contains("effectivePeriod")) << e["resource"]["resourceType"];
  EXPECT_EQ(FhirFolder(dir.string(), "icu-9").next(), 1);
}

// Live: the period ended when the bundle was written, and lasted the context's duration.
TEST(FhirFolder, ALivePeriodEndsNow) {
  test::TempDir tmp;
  FhirFolder folder(tmp / "f", "breathcam");
  const auto now_us = [] {
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  const int64_t before = now_us();
  const json b = json::parse(std::ifstream(folder.write(context(), measured(), {}, true)));
  const int64_t after = now_us();
  bool seen = false;
  for (const json& e : b["entry"]) {
    if (e["resource"]["resourceType"] != "Observation") continue;
    const json& p = e["resource"]["effectivePeriod"];
    const int64_t start = *detail::parse_utc_us(p["start"]), end = *detail::parse_utc_us(p["end"]);
    EXPECT_GE(end, before);
    EXPECT_LE(end, after);
    EXPECT_EQ(end - start, 60'000'000);
    EXPECT_EQ(p["end"], b["timestamp"]);
    seen = true;
  }
  EXPECT_TRUE(seen);
}

TEST(FhirFolder, RefusesWhatItCannotUse) {
  test::TempDir tmp;
  EXPECT_THROW(FhirFolder(tmp / "f", "icu/3"), Error);
  EXPECT_THROW(FhirFolder(tmp / "f", ""), Error);
  std::ofstream(tmp / "file") << "x";
  try {
    FhirFolder(tmp / "file", "bed");
    FAIL() << "a file taken for a folder";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot make the FHIR folder"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace breathcam
